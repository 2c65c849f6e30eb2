"""Units of test-machine columns, converted at the edge to leaffab's internal units.

Inside leaffab a calibration works in mm, N, N mm, s and radians; every column is scaled to those
as it is read, so nothing downstream sees a file's units.
"""

from __future__ import annotations

import math
import re

LBF_N = 4.4482216152605  # pound-force in newtons (exact by definition of the avoirdupois pound)

# factor to the internal unit, per quantity; keys are normalised (see normalise_unit)
FACTORS: dict[str, dict[str, float]] = {
    "force": {"n": 1.0, "kn": 1e3, "mn": 1e-3, "lbf": LBF_N},
    "length": {"mm": 1.0, "m": 1e3, "cm": 10.0, "um": 1e-3, "in": 25.4, "inch": 25.4},
    "time": {"s": 1.0, "sec": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0},
    "angle": {"deg": math.pi / 180, "degree": math.pi / 180, "degrees": math.pi / 180, "°": math.pi / 180,
              "rad": 1.0},
    "moment": {"nmm": 1.0, "nm": 1e3, "mnm": 1.0, "knmm": 1e3, "lbfin": LBF_N * 25.4},
    "count": {"": 1.0, "-": 1.0, "1": 1.0},
}

# unit assumed when a column names none (the CLI help says so)
DEFAULT_UNIT = {"force": "n", "length": "mm", "time": "s", "angle": "deg", "moment": "nmm", "count": ""}

DISPLAY = {"force": "N, kN, mN, lbf", "length": "mm, m, cm, um, in", "time": "s, ms, min, h",
           "angle": "deg, rad", "moment": "N mm, N m", "count": "none"}

UNIT_NAMES = frozenset(u for table in FACTORS.values() for u in table if u and u not in "-1")


def normalise_unit(text: str) -> str:
    """Lower-case a unit and drop brackets, spaces and product signs: ``"[N·m]"`` -> ``"nm"``."""
    u = text.strip().strip("()[]{}").strip()
    u = u.replace("µ", "u").replace("μ", "u")
    return re.sub(r"[\s*·.×]", "", u).lower()


def is_unit(text: str) -> bool:
    """Whether ``text`` reads as one of the known units (brackets allowed)."""
    return normalise_unit(text) in UNIT_NAMES


def factor(quantity: str, unit: str) -> float | None:
    """Scale factor from ``unit`` (as written in a file) to the internal unit, or None if unknown.

    >>> factor("force", "[kN]"), factor("moment", "N m"), factor("length", "")
    (1000.0, 1000.0, 1.0)
    """
    u = normalise_unit(unit) if unit.strip() else DEFAULT_UNIT[quantity]
    return FACTORS[quantity].get(u)
