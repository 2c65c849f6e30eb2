"""Design-file loading: validation, defaults, templates and the TOML round trip."""

import tomllib

import pytest

from leaffab.design import design_from_dict, dump_design, load_design
from leaffab.design.schema import SECTIONS, reference_markdown
from leaffab.errors import LeaffabError
from leaffab.resources import template_names, template_path

PATTERN = {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0}


def load(**sections):
    return design_from_dict({"pattern": dict(PATTERN), **sections})


def test_bundled_templates_load_with_the_papers_numbers():
    assert {"paper-prototype", "theory-identical-kappa"} <= set(template_names())
    proto = load_design(template_path("paper-prototype"))
    assert (proto.pattern.n_cell, proto.pattern.L1_mm, proto.pattern.L2_mm) == (5, 70.0, 30.0)
    assert proto.boundary.kappa_per_width == 0.76 and proto.boundary.rest_angle_deg == -71.8
    assert (proto.pet.cut_length_mm, proto.pet.gap_mm) == (1.0, 11.5)
    assert proto.ball.mass_g == 22.3 and proto.ball.radius_mm == 35.0
    theory = load_design(template_path("theory-identical-kappa"))
    kappas = {theory.creases[c].kappa for c in ("main", "sub", "boundary")}
    assert kappas == {1.0}
    assert (theory.main.rest_angle_deg, theory.boundary.rest_angle_deg) == (120.0, -30.0)


def test_only_pattern_is_required_and_the_rest_defaults_to_the_prototype():
    d = load()
    proto = load_design(template_path("paper-prototype"))
    assert d.creases == proto.creases
    assert d.pet == proto.pet and d.ball == proto.ball
    assert d.pattern.outer_length_mm == 70.0
    assert [layer.name for layer in d.layers] == ["paper_bottom", "vhb", "nylon", "adta", "paper_top", "pet_adhesive", "pet"]


def test_a_crease_section_replaces_its_defaults_as_a_whole():
    d = load(creases={"boundary": {"kappa": 2.0, "rest_angle_deg": -40.0}})
    assert d.boundary.kappa == 2.0 and d.boundary.kappa_per_width is None
    with pytest.raises(LeaffabError, match=r"\[creases.boundary\].*exactly one"):
        load(creases={"boundary": {"rest_angle_deg": -40.0}})
    with pytest.raises(LeaffabError, match="not both"):
        load(creases={"main": {"kappa": 1.0, "kappa_per_width": 1.0, "rest_angle_deg": 10.0}})
    with pytest.raises(LeaffabError, match="rest_angle_deg"):
        load(creases={"main": {"kappa": 1.0}})
    assert load(creases={"sub": {"kappa": 1.0}}).sub.rest_angle_deg is None


@pytest.mark.parametrize(
    "sections, message",
    [
        ({"pattern": {**PATTERN, "n_cell": 2}}, r"\[pattern\] n_cell: must be >= 3"),
        ({"pattern": {**PATTERN, "n_cell": 25}}, r"n_cell: must be <= 24"),
        ({"pattern": {**PATTERN, "n_cell": 5.0}}, r"n_cell: expected an integer"),
        ({"pattern": {**PATTERN, "n_cell": True}}, r"n_cell: expected an integer"),
        ({"pattern": {**PATTERN, "L1_mm": -3.0}}, r"L1_mm: must be >= 0.001 mm"),
        ({"pattern": {**PATTERN, "L2_mm": "thirty"}}, r"L2_mm: expected a finite number in mm"),
        ({"pattern": {**PATTERN, "colour": 1}}, r"\[pattern\]: unknown key 'colour'"),
        ({"pattern": {"n_cell": 5, "L1_mm": 70.0}}, r"missing required key 'L2_mm'"),
        ({}, r"missing required section \[pattern\]"),
        ({"pattern": PATTERN, "gripper": {}}, r"unknown section \[gripper\]"),
        ({"pattern": PATTERN, "creases": {"hinge": {}}}, r"unknown section \[creases.hinge\]"),
        ({"pattern": PATTERN, "creases": {"main": {"kappa": -1.0, "rest_angle_deg": 0.0}}}, r"kappa: must be >= 0"),
        ({"pattern": PATTERN, "creases": {"main": {"kappa": 1.0, "rest_angle_deg": 181.0}}}, r"rest_angle_deg: must be <= 180"),
        ({"pattern": PATTERN, "pet": {"creases": ["hinge"]}}, r"\[pet\] creases: 'hinge' is not one of"),
        ({"pattern": PATTERN, "fabrication": {"sheet_mm": [600.0]}}, r"sheet_mm: expected a list of two numbers"),
        ({"pattern": PATTERN, "layers": [{"name": "a", "material": "m", "thickness_mm": 1.0, "role": "glue"}]}, r"role: 'glue' is not one of"),
    ],
)
def test_bad_values_name_section_and_key(sections, message):
    with pytest.raises(LeaffabError, match=message):
        design_from_dict(sections)


def test_dump_design_reads_back_to_an_equal_design(tmp_path):
    for name in template_names():
        d = load_design(template_path(name))
        p = tmp_path / f"{name}.toml"
        p.write_text(dump_design(d))
        again = load_design(p)
        assert again.creases == d.creases
        for field in ("name", "pattern", "pet", "ball", "fabrication", "layers", "calibration"):
            assert getattr(again, field) == getattr(d, field), field


def test_calibration_data_path_resolves_against_the_design_file(tmp_path):
    sub = tmp_path / "designs"
    sub.mkdir()
    p = sub / "d.toml"
    p.write_text(
        '[pattern]\nn_cell = 5\nL1_mm = 70.0\nL2_mm = 30.0\n'
        '[calibration]\ndata = "../data/test.csv"\nwidth_mm = 25.0\n'
    )
    d = load_design(p)
    assert d.calibration.data == (tmp_path / "data" / "test.csv").resolve()


def test_reference_documents_every_key_with_its_unit():
    text = reference_markdown()
    for s in SECTIONS:
        for k in s.keys:
            assert f"`{k.name}`" in text
    assert "| `L1_mm` | float | mm |" in text


def test_toml_parse_errors_name_the_file(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("[pattern\nn_cell = 5\n")
    with pytest.raises(LeaffabError, match=r"broken.toml: not a valid TOML file"):
        load_design(p)
    assert tomllib  # the loader uses the standard library parser
