"""Shared test helpers: run the CLI in-process and write small design files; the test-wide
settings (design-space grid, hypothesis profiles) and the session's one prototype cut."""

from __future__ import annotations

import os
import shutil
import textwrap
from pathlib import Path

import pytest
from hypothesis import settings

from leaffab.cli import main

# The report's design-space map at 2 x 2 (4 trial cuts instead of 25) for every build and report of
# the suite, subprocesses included; the map's own tests (tests/test_design_space.py) give their grid.
os.environ.setdefault("LEAFFAB_DESIGN_SPACE_GRID", "2")

# CI runs every property test on the same examples (derandomize: the examples follow from the test
# alone), so a run is repeatable and a failure is the same on a rerun; locally hypothesis explores.
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev")
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "dev"))

PROTOTYPE_PATTERN = """
[pattern]
n_cell = 5
L1_mm = 70.0
L2_mm = 30.0
"""


@pytest.fixture(scope="session")
def prototype():
    """The bundled paper-prototype design."""
    from leaffab.design import load_design
    from leaffab.resources import template_path

    return load_design(template_path("paper-prototype"))


@pytest.fixture(scope="session")
def theory():
    """The bundled identical-kappa theory design (rest 120, -30 deg)."""
    from leaffab.design import load_design
    from leaffab.resources import template_path

    return load_design(template_path("theory-identical-kappa"))


@pytest.fixture(scope="session")
def prototype_cut_folder(tmp_path_factory):
    """``leaffab cut`` of the bundled prototype, made once per session (and per xdist worker). Read
    it; a test that changes files takes :func:`prototype_cut_copy`."""
    out = tmp_path_factory.mktemp("prototype-cut")
    assert main(["cut", str(_template("paper-prototype")), "-o", str(out)]) == 0
    return out


@pytest.fixture
def prototype_cut_copy(prototype_cut_folder, tmp_path):
    """A copy of the session's prototype cut that the test may change."""
    return Path(shutil.copytree(prototype_cut_folder, tmp_path / "cut"))


@pytest.fixture(scope="session")
def bundled_build(tmp_path_factory):
    """(the finished process, its output folder) of ``leaffab build -o out`` without a design, run as
    a process from an empty folder with no PYTHONPATH: the bundled prototype as a user first builds
    it. Made once per session; read only."""
    import subprocess
    import sys

    cwd = tmp_path_factory.mktemp("bundled-build")
    out = cwd / "out"
    r = subprocess.run([sys.executable, "-m", "leaffab", "build", "-o", str(out)], capture_output=True, text=True,
                       cwd=cwd, env={**os.environ, "PYTHONPATH": ""}, timeout=600)
    return r, out


def _template(name: str) -> Path:
    from leaffab.resources import template_path

    return template_path(name)


@pytest.fixture
def run_cli(capsys):
    """Run ``leaffab ARGS`` in-process; returns (exit status, stdout, stderr)."""

    def run(*args: str):
        code = main([str(a) for a in args])
        captured = capsys.readouterr()
        return code, captured.out, captured.err

    return run


@pytest.fixture
def write_design(tmp_path):
    """Write a design file from TOML text (dedented) and return its path."""

    def write(text: str, name: str = "design.toml") -> Path:
        p = tmp_path / name
        p.write_text(textwrap.dedent(text))
        return p

    return write
