"""The README stays true: its design-file reference is the schema's, its pictures exist."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

pytestmark = pytest.mark.skipif(not README.exists(), reason="README.md not present (tests run outside a checkout)")


def test_design_reference_matches_the_schema():
    import importlib.util

    spec = importlib.util.spec_from_file_location("readme_reference", ROOT / "docs" / "readme_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = README.read_text()
    assert mod.render(text) == text, "run `python docs/readme_reference.py` to update the README"


def test_every_picture_in_the_readme_exists():
    for path in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README.read_text()):
        assert (ROOT / path).is_file(), path


def test_quick_start_has_exactly_the_two_commands():
    text = README.read_text()
    quick = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```sh\n(.*?)```", quick, re.S)
    assert len(blocks) == 2
    assert "leaffab build" in blocks[0] and "pip install" in blocks[0]
    assert '".[test]"' in blocks[1] and "pytest" in blocks[1]


def test_ci_runs_the_readmes_test_command():
    quick = README.read_text().split("## Quick start", 1)[1].split("\n## ", 1)[0]
    command = re.findall(r"```sh\n(.*?)```", quick, re.S)[1].strip()
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()
    assert ci[-1] == command and "pytest -n 2" in command
