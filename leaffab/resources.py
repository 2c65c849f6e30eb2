"""Files bundled with leaffab: design templates and the example calibration data.

In a wheel they live at ``leaffab/_bundled/``; in a source checkout (editable install) at the
repository's top-level ``templates/`` and ``calibration/``.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def bundled_dir(name: str) -> Path:
    """Folder of bundled files: ``"templates"`` or ``"calibration"``."""
    for candidate in (_PACKAGE / "_bundled" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"bundled folder {name!r} is missing from this leaffab installation")


def template_path(name: str = "paper-prototype") -> Path:
    """Path of a bundled design template, by stem (``paper-prototype``, ``theory-identical-kappa``)."""
    return bundled_dir("templates") / f"{name}.toml"


def template_names() -> list[str]:
    """Stems of every bundled design template, sorted."""
    return sorted(p.stem for p in bundled_dir("templates").glob("*.toml"))
