"""Units of test-machine columns, converted at the edge to leaffab's internal units.

Inside leaffab a calibration works in mm, N, N mm, s and radians; every column is scaled to those
as it is read, so nothing downstream sees a file's units. A unit that is not in this table is kept
as written and marked unknown for its own column only (its scale is None).

A units library (pint) was considered: it would parse more spellings, but its import alone costs
about as long as reading a 200k-row file, and testing machines write a small, closed set of units.
"""

from __future__ import annotations

import math
import re

LBF_N = 4.4482216152605  # pound-force in newtons (exact by definition of the avoirdupois pound)
KGF_N = 9.80665  # kilogram-force (standard gravity, exact)

# factor to the internal unit, per quantity; keys are normalised (see normalise_unit)
FACTORS: dict[str, dict[str, float]] = {
    "force": {"n": 1.0, "kn": 1e3, "mn": 1e-3, "lbf": LBF_N, "kgf": KGF_N, "gf": KGF_N * 1e-3},
    "length": {"mm": 1.0, "m": 1e3, "cm": 10.0, "um": 1e-3, "in": 25.4, "inch": 25.4},
    "time": {"s": 1.0, "sec": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0, "hr": 3600.0, "秒": 1.0},
    "angle": {"deg": math.pi / 180, "degree": math.pi / 180, "degrees": math.pi / 180, "°": math.pi / 180,
              "grad": math.pi / 180, "rad": 1.0},
    "moment": {"nmm": 1.0, "nm": 1e3, "mnm": 1.0, "knmm": 1e3, "knm": 1e6, "lbfin": LBF_N * 25.4,
               "ncm": 10.0},
    # MTS counts segments (half cycles): two per cycle
    "count": {"": 1.0, "-": 1.0, "1": 1.0, "cycles": 1.0, "cycle": 1.0, "count": 1.0, "#": 1.0, "segments": 0.5,
              "segmente": 0.5, "segment": 0.5},
}

# unit assumed when a column names none (the CLI help says so)
DEFAULT_UNIT = {"force": "n", "length": "mm", "time": "s", "angle": "deg", "moment": "nmm", "count": ""}

DISPLAY = {"force": "N, kN, mN, lbf, kgf", "length": "mm, m, cm, um, in", "time": "s, ms, min, h",
           "angle": "deg, rad", "moment": "N mm, N m, N cm, kN m", "count": "none"}

UNIT_NAMES = frozenset(u for table in FACTORS.values() for u in table if u and u not in "-1#")
# Units that machines write for channels leaffab does not use: recognised as units (so a units row
# is told from a header), never as one of the six roles.
OTHER_UNITS = frozenset({"%", "mpa", "pa", "kpa", "gpa", "n/mm2", "n/mm²", "mm/mm", "mm/s", "mm/min", "hz", "v",
                         "mv", "mv/v", "°c", "c", "k", "d", "1/s", "j", "w", "n/mm", "n/m", "kg", "g",
                         "counts", "bit", "ue", "µe", "um/m", "-"})


def normalise_unit(text: str) -> str:
    """Lower-case a unit and drop brackets, spaces and product signs: ``"[N·m]"`` -> ``"nm"``."""
    u = text.strip().strip("()[]{}").strip()
    u = u.replace("µ", "u").replace("μ", "u").replace("º", "°")
    return re.sub(r"[\s*·.×⋅]", "", u).lower()


def is_unit(text: str) -> bool:
    """Whether ``text`` reads as one of the known units (brackets allowed)."""
    return normalise_unit(text) in UNIT_NAMES


def looks_like_unit(text: str) -> bool:
    """A unit leaffab knows or one testing machines write for other channels (``%``, ``MPa``, ``d``)."""
    u = normalise_unit(text)
    return u in UNIT_NAMES or u in OTHER_UNITS


def quantity_of(unit: str) -> str | None:
    """The quantity a known unit measures (``"kN"`` -> ``"force"``), None when unknown or empty."""
    u = normalise_unit(unit)
    if not u:
        return None
    for quantity, table in FACTORS.items():
        if quantity != "count" and u in table:
            return quantity
    return None


def factor(quantity: str, unit: str) -> float | None:
    """Scale factor from ``unit`` (as written in a file) to the internal unit, or None if unknown.

    >>> factor("force", "[kN]"), factor("moment", "N m"), factor("length", "")
    (1000.0, 1000.0, 1.0)
    """
    u = normalise_unit(unit) if unit.strip() else DEFAULT_UNIT[quantity]
    return FACTORS[quantity].get(u)


# factor from leaffab's internal unit to SI, for `leaffab inspect` (scale_to_si = file unit -> SI)
INTERNAL_TO_SI = {"force": 1.0, "length": 1e-3, "time": 1.0, "angle": 1.0, "moment": 1e-3, "count": 1.0}
