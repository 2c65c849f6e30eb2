"""Shared test helpers: run the CLI in-process and write small design files."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from leaffab.cli import main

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
