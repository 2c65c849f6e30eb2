"""The user's own design cuts: default stack and fabrication settings, a sheet large
enough, n = 4..12, L1 = 40..150 mm, L2/L1 = 0.25..0.7. A refused design names a change that,
applied to its design file, cuts."""

from __future__ import annotations

import tomllib

import pytest

from leaffab.cli import main
from leaffab.design import design_from_dict
from leaffab.errors import LeaffabError
from leaffab.asbuilt import fabricate
from leaffab.resources import template_path


def _data(n, L1, ratio, **changes):
    data = tomllib.loads(template_path("paper-prototype").read_text())
    data.pop("calibration")
    data["pattern"].update(n_cell=n, L1_mm=float(L1), L2_mm=round(L1 * ratio, 3), outer_length_mm=float(L1))
    data["fabrication"]["sheet_mm"] = [2000.0, 2000.0]
    for dotted, value in changes.items():
        node = data
        *path, key = dotted.split(".")
        for part in path:
            node = node[part]
        node[key] = value
    return data


# Every 7th design of the benchmark grid (benchmarks/bench_design_space.py: n = 4..12 x
# L1 = 40, 70, 110, 150 mm x L2/L1 = 0.25, 0.43, 0.55, 0.7, 144 designs), first one included: 21
# designs spread over the whole range, small enough for CI.
FULL = [(n, L1, r) for n in range(4, 13) for L1 in (40, 70, 110, 150) for r in (0.25, 0.43, 0.55, 0.7)]
GRID = FULL[::7]


@pytest.fixture(scope="module")
def outcomes():
    out = {}
    for n, L1, r in GRID:
        try:
            fabricate(design_from_dict(_data(n, L1, r)), suggest=False)  # cuts or not; no suggestion search
            out[(n, L1, r)] = None
        except LeaffabError as exc:
            out[(n, L1, r)] = exc
    return out


def test_at_least_90_percent_of_the_design_range_cuts(outcomes):
    made = sum(e is None for e in outcomes.values())
    assert made / len(outcomes) >= 0.9, {k: str(e) for k, e in outcomes.items() if e is not None}


def _write(folder, data):
    from test_fabrication_rules import _write as write

    folder.mkdir()
    return write(folder, data)


def _apply(data, change):
    node = data
    for part in change.section.split("."):
        node = node[part]
    node[change.key] = change.value
    return data


REFUSED = [
    # (design, changes) refused for a physical reason: folds past the thickness rule's 180 deg
    ((5, 70, 0.43), {"fabrication.fold_margin_deg": 60.0}),
    # n = 12 on a small leaf: the PET bond on both sides would be under 0.5 mm wide
    ((12, 40, 0.25), {}),
    # a boundary crease (L2 = 6 mm, below the range) too short for its PET to bond on both sides
    # clear of the main creases' thickness rule
    ((5, 40, 0.15), {}),
]


@pytest.mark.parametrize("design, changes", REFUSED)
def test_a_refused_design_names_crease_angle_or_thickness_and_a_change_that_cuts(tmp_path, capsys, design, changes):
    data = _data(*design, **changes)
    path = _write(tmp_path / "d", data)
    assert main(["cut", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("leaffab: error: ") and err.count("\n") == 1
    assert "crease" in err and " mm" in err and "makes it cut" in err, err
    with pytest.raises(LeaffabError) as exc:
        fabricate(design_from_dict(data))
    change = exc.value.suggestion
    assert change is not None and change.text() in err
    # apply the suggested change to the design file itself and cut again
    fixed = _write(tmp_path / "fixed", _apply(data, change))
    assert main(["cut", str(fixed), "-o", str(tmp_path / "out2")]) == 0
    assert (tmp_path / "out2" / "paper_top.dxf").exists()


def test_fold_past_180_deg_says_what_the_laminate_reaches():
    with pytest.raises(LeaffabError) as exc:
        fabricate(design_from_dict(_data(5, 70, 0.43, **{"fabrication.fold_margin_deg": 60.0})))
    msg = str(exc.value)
    assert "crease main_inner O-A1, layer paper_top (0.663 mm from the hinge plane" in msg
    assert "reaches 129.8 deg" in msg and "holds only below 120.0 deg" in msg


def test_the_map_agrees_with_leaffab_cut_on_each_point(tmp_path, capsys):
    from dataclasses import replace

    from leaffab.design import load_design
    from leaffab.asbuilt.design_space import cut_map

    base = load_design(template_path("paper-prototype"))
    d = replace(base, pattern=replace(base.pattern, n_cell=4))
    points = cut_map(d, L1_mm=[40.0], ratios=[0.25, 0.7])
    assert [p.cuts for p in points] == [False, True]
    assert points[0].reason == "PET not bonded on both sides"
    for k, p in enumerate(points):
        data = _data(4, p.L1_mm, p.L2_mm / p.L1_mm)
        code = main(["cut", str(_write(tmp_path / f"d{k}", data)), "-o", str(tmp_path / f"o{k}")])
        assert code == (0 if p.cuts else 2)


def test_report_maps_where_the_design_family_cuts_with_the_design_marked():
    from leaffab.design import load_design
    from leaffab.progress import silent
    from leaffab.report.document import _space_section

    section, data = _space_section(load_design(template_path("paper-prototype")), silent, 5)
    assert data["n_cell"] == 5 and len(data["points"]) == 25  # 5 x 5
    assert {(p["L1_mm"], p["L2_mm"]) for p in data["points"]} >= {(40.0, 10.0), (150.0, 105.0)}
    assert data["success_rate"] == sum(p["cuts"] for p in data["points"]) / 25
    assert data["larger_bed_rate"] == sum(p["cuts_on_larger_bed"] for p in data["points"]) / 25
    assert data["sheet_mm"] == [610.0, 457.0] and "on its bed (610 x 457 mm" in section.body
    assert section.title == "Where it can be made"
    assert '<img src="data:image/svg+xml;base64,' in section.body and "the star is paper-prototype" in section.body


def test_the_map_answers_for_the_designs_own_bed_with_a_larger_bed_as_a_class_of_its_own(tmp_path):
    from dataclasses import replace

    from leaffab.design import load_design
    from leaffab.asbuilt.design_space import LARGER_BED, cut_map

    base = load_design(template_path("paper-prototype"))
    d = replace(base, fabrication=replace(base.fabrication, sheet_mm=(400.0, 400.0)))
    points = cut_map(d, L1_mm=[40.0, 150.0], ratios=[0.43])
    assert [p.reason for p in points] == [None, LARGER_BED]
    assert points[1].cuts_on_larger_bed and not points[1].cuts
    assert "turned by 90 deg" in points[1].message  # the bed refusal names both orientations
    for k, p in enumerate(points):
        data = _data(5, p.L1_mm, p.L2_mm / p.L1_mm)
        data["fabrication"]["sheet_mm"] = [400.0, 400.0]
        assert main(["cut", str(_write(tmp_path / f"d{k}", data)), "-o", str(tmp_path / f"o{k}")]) == (0 if p.cuts else 2)
    # and on a bed large enough it cuts
    data = _data(5, 150.0, 0.43)
    assert main(["cut", str(_write(tmp_path / "big", data)), "-o", str(tmp_path / "ob")]) == 0


def _with(design, **changes):
    """``design`` with dotted changes (``fabrication.kerf_mm``, ``fabrication.comb.tooth_depth_mm``)."""
    from dataclasses import replace

    def set_in(obj, path, value):
        if len(path) == 1:
            return replace(obj, **{path[0]: value})
        return replace(obj, **{path[0]: set_in(getattr(obj, path[0]), path[1:], value)})

    for dotted, value in changes.items():
        design = set_in(design, dotted.split("."), value)
    return design


def _cut_verdict(design, L1_mm, L2_mm):
    """(reason, message) of ``leaffab cut`` itself for the design at (L1, L2), on the design's own
    bed and, when that is refused for its size, on a bed large enough: the whole fabrication and the
    shop plan of the files (:func:`leaffab.fabrication.cutset.cut_outputs`), nothing of the map."""
    from dataclasses import replace

    from leaffab.asbuilt.design_space import LARGER_BED, reason_of, variant
    from leaffab.fabrication.cutset import cut_outputs

    def cut(d):
        try:
            cut_outputs(d, fab=fabricate(d, suggest=False), formats=("dxf",))
        except LeaffabError as exc:
            return str(exc)
        return None

    large = variant(design, L1_mm, L2_mm)
    own = cut(replace(large, fabrication=replace(large.fabrication, sheet_mm=design.fabrication.sheet_mm)))
    if own is None:
        return None, None
    if own.startswith("[fabrication] sheet_mm"):
        on_large = cut(large)
        return (LARGER_BED, own) if on_large is None else (reason_of(on_large), on_large)
    return reason_of(own), own


def _prototype():
    from leaffab.design import load_design

    return load_design(template_path("paper-prototype"))


def _theory():
    from leaffab.design import load_design

    return load_design(template_path("theory-identical-kappa"))


# A neck that no named feature shows: every tooth, tooth side, tooth depth and comb gap is at least
# twice the 0.15 mm kerf, yet near its corner F1 on the leaf's edge the tidied paper_bottom piece of
# panel O-B12-F1-A1 narrows to about 0.12 mm, and the cut refuses it (docs/model.md §8). A map that
# judged a design from the named features alone, with any margin up to 2x, would call it "cuts".
NECK_CASE = "n = 12, 0.15 mm kerf: a neck narrower than every named feature"
NECK_CHANGES = {"pattern.n_cell": 12, "fabrication.kerf_mm": 0.15, "fabrication.adhesive_inset_mm": 0.25,
                "fabrication.comb.tooth_pitch_mm": 3.0, "fabrication.comb.tooth_depth_mm": 1.5,
                "fabrication.comb.side_clearance_mm": 0.3}


# Designs whose maps hold every class the map draws, each on a few points of its grid: cuts on the
# bed, cuts on a larger bed only, and a refusal from each stage of the cut (the as-built plan, the
# kerf features, the layers as built, the shop plan's pins).
MAP_CASES = {
    "prototype: cuts, and only on a larger bed": (_prototype, {}, [40.0, 150.0], [0.25, 0.7]),
    "n = 4: a PET strip not bonded on both sides": (_prototype, {"pattern.n_cell": 4}, [40.0, 95.0], [0.25]),
    "theory, 4 mm adhesive inset: no room for adhesive": (_theory, {"fabrication.adhesive_inset_mm": 4.0},
                                                          [40.0, 95.0], [0.25]),
    "60 deg fold margin: beyond the thickness rule": (_prototype, {"fabrication.fold_margin_deg": 60.0}, [40.0],
                                                      [0.25]),
    "0.3 mm kerf: a feature below the kerf": (_prototype, {"fabrication.kerf_mm": 0.3}, [40.0], [0.7]),
    "0.5 mm head clearance: the head strikes the pins": (_prototype, {"fabrication.head_clearance_mm": 0.5},
                                                        [40.0], [0.25]),
    NECK_CASE: (_theory, NECK_CHANGES, [79.0], [36.0 / 79.0]),
}


@pytest.fixture(scope="module")
def map_points():
    from leaffab.asbuilt.design_space import cut_map

    out = {}
    for case, (make, changes, L1s, ratios) in MAP_CASES.items():
        design = _with(make(), **changes)
        out[case] = design, cut_map(design, L1_mm=L1s, ratios=ratios)
        assert len(out[case][1]) == len(L1s) * len(ratios)
    return out


@pytest.mark.parametrize("case", list(MAP_CASES))
def test_each_trial_cut_of_the_map_gives_the_verdict_and_message_of_leaffab_cut(map_points, case):
    design, points = map_points[case]
    for p in points:
        assert (p.reason, p.message) == _cut_verdict(design, p.L1_mm, p.L2_mm), (case, p.L1_mm, p.L2_mm)


def test_the_map_cases_hold_every_class_they_are_named_for(map_points):
    # the comparison above compares something: each class of the map turns up in the cases
    from leaffab.asbuilt.design_space import LARGER_BED

    seen = {p.reason for _, points in map_points.values() for p in points}
    assert seen == {None, LARGER_BED, "PET not bonded on both sides", "no room for adhesive",
                    "fold beyond the thickness rule", "feature below the kerf", "laser head strikes the pins"}


def test_the_neck_case_refuses_a_neck_while_every_named_feature_is_twice_the_kerf(map_points):
    # what makes the case worth comparing: the refusal comes from the tidied geometry, not from any
    # width a design file names (the comb gaps from the as-built plan, the rest from the design)
    from leaffab.asbuilt import solve
    from leaffab.asbuilt.design_space import variant

    design, (point,) = map_points[NECK_CASE]
    assert point.reason == "feature below the kerf" and "a neck of panel" in point.message
    comb, kerf = design.fabrication.comb, design.fabrication.kerf_mm
    plan = solve(variant(design, point.L1_mm, point.L2_mm), cache=None).require_plan()
    gaps = [g.gap_mm for by_layer in plan.gaps.values() for g in by_layer.values()]
    named = [comb.side_clearance_mm, comb.tooth_pitch_mm - comb.side_clearance_mm, comb.tooth_depth_mm, *gaps]
    assert min(named) >= 2 * kerf, named
