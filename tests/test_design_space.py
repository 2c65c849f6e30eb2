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
    from leaffab.report.document import _space_section

    section, data = _space_section(load_design(template_path("paper-prototype")), lambda message: None, 5)
    assert data["n_cell"] == 5 and len(data["points"]) == 25  # 5 x 5
    assert {(p["L1_mm"], p["L2_mm"]) for p in data["points"]} >= {(40.0, 10.0), (150.0, 105.0)}
    assert data["success_rate"] == sum(p["cuts"] for p in data["points"]) / 25
    assert section.title == "Where it can be made"
    assert '<img src="data:image/svg+xml;base64,' in section.body and "the star is paper-prototype" in section.body
