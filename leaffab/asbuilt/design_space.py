"""Where a design family can be made: ``leaffab cut`` tried over the (L1, L2) plane for
one n, with the design's own stack and fabrication settings on a sheet large enough, and for each
design that is refused the physical reason, in a few words."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from leaffab.errors import LeaffabError

L1_RANGE_MM = (40.0, 150.0)
RATIO_RANGE = (0.25, 0.7)
GRID_POINTS = 5
"""Points per axis of the report's map by default (25 trial cuts)."""
MAX_GRID_POINTS = 20
GRID_ENV = "LEAFFAB_DESIGN_SPACE_GRID"
"""Environment variable that sets the points per axis when no ``--design-space-grid`` is given
(the test suite sets 2, except for the map's own tests)."""
_REASONS = (
    ("PET strip", "PET not bonded on both sides"),
    (">= 180 deg", "fold beyond the thickness rule"),
    ("no room for adhesive", "no room for adhesive"),
    ("collides", "layers collide"),
    ("pieces instead of", "set-backs swallow a panel"),
    ("overlap or touch", "PET strips overlap"),
    ("kerf", "feature below the kerf"),
)


@dataclass(frozen=True)
class SpacePoint:
    """One design of the map: cut (``reason`` None) or refused for ``reason`` (``message`` in full)."""

    L1_mm: float
    L2_mm: float
    reason: str | None
    message: str | None = None

    @property
    def cuts(self) -> bool:
        return self.reason is None


def reason_of(message: str) -> str:
    """A short name for the refusal ``message``."""
    for needle, name in _REASONS:
        if needle in message:
            return name
    return "other"


def variant(design, L1_mm: float, L2_mm: float):
    """``design`` with other L1, L2 (outer main crease scaled with L1) on a sheet large enough."""
    p = design.pattern
    pattern = replace(p, L1_mm=float(L1_mm), L2_mm=float(L2_mm), outer_length_mm=float(L1_mm) * p.outer_length_mm / p.L1_mm)
    fab = replace(design.fabrication, sheet_mm=(1e4, 1e4))
    return replace(design, pattern=pattern, fabrication=fab, source=None)


def try_cut(design) -> str | None:
    """None if ``leaffab cut`` would write files for ``design``, else its error message."""
    from leaffab.asbuilt.views import fabricate

    try:
        fabricate(design, suggest=False)
    except LeaffabError as exc:
        return str(exc)
    return None


def grid_points(value: int | str | None = None, *, environ=None) -> int:
    """Points per axis of the map: ``value`` (``--design-space-grid``), else the environment
    variable :data:`GRID_ENV`, else :data:`GRID_POINTS`; 2 to :data:`MAX_GRID_POINTS`."""
    import os

    env = os.environ if environ is None else environ
    where, raw = ("--design-space-grid", value) if value is not None else (GRID_ENV, env.get(GRID_ENV))
    if raw is None or (isinstance(raw, str) and not raw.strip()):
        return GRID_POINTS
    try:
        n = int(str(raw).strip())
    except ValueError:
        n = None
    if n is None or not 2 <= n <= MAX_GRID_POINTS:
        raise LeaffabError(f"{where} {raw}: expected a whole number of grid points per axis, 2 to {MAX_GRID_POINTS}")
    return n


def cut_map(design, *, points: int = GRID_POINTS, L1_mm=None, ratios=None) -> tuple[SpacePoint, ...]:
    """Every (L1, L2 = ratio L1) of the grid for the design's n (``points`` squared over L1
    40..150 mm and L2/L1 0.25..0.7, or the given ``L1_mm`` and ``ratios``), in row order."""
    L1s = np.linspace(*L1_RANGE_MM, points) if L1_mm is None else np.asarray(L1_mm, dtype=float)
    rs = np.linspace(*RATIO_RANGE, points) if ratios is None else np.asarray(ratios, dtype=float)
    out = []
    for r in rs:
        for L1 in L1s:
            L2 = round(float(L1 * r), 3)
            msg = try_cut(variant(design, float(L1), L2))
            out.append(SpacePoint(float(L1), L2, None if msg is None else reason_of(msg), msg))
    return tuple(out)


def success_rate(points) -> float:
    return sum(p.cuts for p in points) / len(points)
