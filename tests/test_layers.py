"""The package layers point down (the contract in pyproject.toml, checked by import-linter), the
import graph it checks holds the imports inside functions too, and no module reaches into another
module's private names."""

from __future__ import annotations

import ast
from pathlib import Path

import leaffab

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path(leaffab.__file__).resolve().parent


def test_the_import_layers_of_pyproject_hold_for_the_installed_package():
    from importlinter import cli

    # exhaustive = true: a new top-level module outside every layer breaks the contract too
    # no_cache: the linter would otherwise leave .import_linter_cache/ in the working folder
    assert cli.lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True) == 0


def test_the_checked_graph_includes_imports_made_inside_functions():
    # leaffab imports heavy modules lazily (inside the function that uses them); a contract that saw
    # only module-level imports would pass a cycle through such an import.
    import grimp

    g = grimp.build_graph("leaffab", include_external_packages=False)
    assert "leaffab.fabrication.plan" in g.find_modules_directly_imported_by("leaffab.asbuilt.model")
    assert g.find_shortest_chain("leaffab.energy", "leaffab.fabrication") is None
    assert g.find_shortest_chain("leaffab.fabrication", "leaffab.energy") is None
    assert g.find_shortest_chain("leaffab.kinematics", "leaffab.energy") is None
    assert g.find_shortest_chain("leaffab.dynamics", "leaffab.commands") is None


def test_no_module_imports_a_private_name_of_another_module():
    crossing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("leaffab"):
                crossing += [f"{path.relative_to(PACKAGE)}:{node.lineno} {node.module}.{a.name}" for a in node.names
                             if a.name.startswith("_") and not a.name.startswith("__")]
    assert crossing == []
