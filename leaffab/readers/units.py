"""Units of test-machine columns, parsed with pint and converted at the edge to leaffab's units.

Inside leaffab a calibration works in mm, N, N mm, s and radians; every column is scaled to those
as it is read, so nothing downstream sees a file's units. The parsing and the conversion factors
are pint's (a maintained units library: gram-force, kilogram-force, pound-force, ounce-force,
inch, minute, hour, every SI prefix, products and quotients), after a small table of the spellings
testing machines write that pint reads otherwise or not at all:

* ``Nm``, ``Nmm``, ``kNm``, ``lbf-in``, ``in·lb``, ``kgf·cm`` (products written without a sign, or
  with ``·``, ``.``, ``-`` or a space) are moments; ``Nm`` is a newton metre, never a nanometre;
* ``Grad`` (German) and ``°`` are degrees, not gradians; ``sec``, ``秒`` are seconds, ``分`` minutes;
* ``cycles``, ``count``, ``#``, ``-`` are cycle counts, ``segments`` half cycles (MTS);
* on a force or moment column a mass unit is the weight of that mass (``g``, ``kg``, ``lb`` are
  written for gram-, kilogram- and pound-force; ``in·lb`` is an inch-pound-force): standard gravity,
  9.80665 m/s^2, exact by definition.

pint and its unit registry (about half a second to import and build) are loaded on the first
unit parsed, so the CLI does not pay for them unless it reads a file.
"""

from __future__ import annotations

import functools
import re
import unicodedata
from dataclasses import dataclass

LBF_N = 4.4482216152605  # pound-force in newtons (exact by definition of the avoirdupois pound)
KGF_N = 9.80665  # kilogram-force (standard gravity, exact)

ROLE_QUANTITIES = ("force", "length", "time", "angle", "moment")
# pint unit each role quantity is converted to (leaffab's internal units)
INTERNAL = {"force": "newton", "length": "millimeter", "time": "second", "angle": "radian",
            "moment": "newton * millimeter"}

# unit assumed when a column names none (the CLI help says so); shown as written here
DEFAULT_UNIT = {"force": "N", "length": "mm", "time": "s", "angle": "deg", "moment": "N mm", "count": ""}

DISPLAY = {"force": "N, kN, mN, gf, kgf, lbf, ozf", "length": "mm, m, cm, um, in", "time": "s, ms, min, h",
           "angle": "deg, rad", "moment": "N mm, N m, N cm, kN m, in lbf, kgf cm", "count": "none"}

# factor from leaffab's internal unit to SI, for `leaffab inspect` (scale_to_si = file unit -> SI)
INTERNAL_TO_SI = {"force": 1.0, "length": 1e-3, "time": 1.0, "angle": 1.0, "moment": 1e-3, "count": 1.0}

# cycle counters: factor to cycles (MTS counts segments, two per cycle)
COUNT = {"": 1.0, "-": 1.0, "1": 1.0, "cycles": 1.0, "cycle": 1.0, "count": 1.0, "counts": 1.0, "#": 1.0,
         "segments": 0.5, "segmente": 0.5, "segment": 0.5, "zyklen": 1.0, "cicli": 1.0}

# vendor spellings -> what pint reads (keys: lower case, product signs and spaces removed)
_ALIASES = {
    "nm": "N*m", "nmm": "N*mm", "ncm": "N*cm", "knm": "kN*m", "knmm": "kN*mm", "mnm": "mN*m", "cnm": "cN*m",
    "lbfin": "lbf*in", "inlbf": "in*lbf", "inlb": "in*lbf", "lbin": "lbf*in", "inlbs": "in*lbf", "lbsin": "lbf*in",
    "lbfft": "lbf*ft", "ftlbf": "ft*lbf", "ftlb": "ft*lbf", "lbft": "lbf*ft", "ozfin": "ozf*in", "inozf": "in*ozf",
    "ozin": "ozf*in", "inoz": "in*ozf", "kgfcm": "kgf*cm", "kgcm": "kgf*cm", "kgfm": "kgf*m", "kgm": "kgf*m",
    "kgfmm": "kgf*mm", "gfcm": "gf*cm", "gfmm": "gf*mm", "kpcm": "kgf*cm", "kp": "kgf",
    "lbs": "lbf", "lb": "lbf", "lbf": "lbf", "kgf": "kgf", "gf": "gf", "ozf": "ozf", "oz": "ozf", "grf": "gf",
    "grad": "degree", "°": "degree", "deg": "degree", "degree": "degree", "degrees": "degree", "rad": "radian",
    "sec": "s", "secs": "s", "s": "s", "秒": "s", "分": "min", "mins": "min", "min": "min", "hr": "h", "hrs": "h",
    "h": "h", "ms": "ms", "msec": "ms", "inch": "inch", "inches": "inch", "in": "inch", "um": "um", "mm": "mm",
    "cm": "cm", "m": "m", "n": "N", "kn": "kN", "mn": "mN", "cn": "cN", "dn": "dN",
}
# units that pint cannot read but testing machines write for channels leaffab does not use:
# recognised as units (so a units row is told from a header), never as one of the roles
OTHER_UNITS = frozenset({"mpa", "pa", "kpa", "gpa", "n/mm2", "n/mm²", "°c", "c", "ue", "µe", "με", "um/m", "bit",
                         "v", "mv", "mv/v", "d", "%", "mm/min", "mm/s", "hz", "n/mm", "n/m", "j", "w", "k",
                         "1/s"})
_ANGLES = {"radian", "degree", "arcminute", "arcsecond", "turn", "revolution", "milliradian", "microradian"}
_ENERGY = ("joule", "erg", "calorie", "watt_hour", "electron_volt", "british_thermal_unit")
_SUPERSCRIPTS = str.maketrans({"²": "**2", "³": "**3"})


@dataclass(frozen=True)
class Unit:
    """A unit as written in a file: what it measures and its factor to leaffab's internal unit.

    ``quantity`` is one of ``force``, ``length``, ``time``, ``angle``, ``moment``, ``count``, or
    ``mass`` / ``mass_length`` (a force / moment written as the weight of a mass), or ``other``
    (a unit of a channel leaffab does not use: ``MPa``, ``V``, ``%``); ``factor`` is None for other.
    """

    text: str
    quantity: str
    factor: float | None
    name: str


def normalise_unit(text: str) -> str:
    """A unit without brackets, in NFKC form (half-width and full-width letters made one), with
    ``µ`` as ``u``: ``"［N·m］"`` -> ``"N·m"``."""
    u = unicodedata.normalize("NFKC", text).strip()
    while len(u) >= 2 and u[0] in "([{" and u[-1] in ")]}":
        u = u[1:-1].strip()
    return u.replace("µ", "u").replace("μ", "u").replace("º", "°")


def _compact(u: str) -> str:
    return re.sub(r"[\s*·.×⋅\-]", "", u).lower()


@functools.cache
def _registry():
    """pint's default registry, built once per process (building it takes about 0.3 s)."""
    import pint

    return pint.UnitRegistry()


@functools.lru_cache(maxsize=4096)
def parse(text: str) -> Unit | None:
    """The unit ``text`` names (brackets allowed), or None when it is no unit pint or the vendor
    table knows.

    >>> parse("[kgf·cm]").quantity, round(parse("[kgf·cm]").factor, 5)
    ('moment', 98.0665)
    >>> parse("Fz") is None
    True
    """
    u = normalise_unit(text)
    low = u.lower()
    if low in COUNT:
        return Unit(text, "count", COUNT[low], low)
    if len(u) > 24 or not re.search(r"[^\W\d_]|[°%#]", u):
        return None
    alias = _ALIASES.get(_compact(u))
    candidates = [alias] if alias else []
    # products written with a space, a middle dot or a point between the symbols
    candidates.append(re.sub(r"(?<=[^\W\d_])\s*[·.×⋅*\-]\s*(?=[^\W\d_])|(?<=[^\W\d_])\s+(?=[^\W\d_])", "*", u)
                      .translate(_SUPERSCRIPTS))
    candidates.append(re.sub(r"(?<=[^\W\d_])(\d)$", r"**\1", candidates[-1]))
    for cand in candidates:
        unit = _pint_unit(text, cand)
        if unit is not None:
            return unit
    if low in OTHER_UNITS:
        return Unit(text, "other", None, low)
    return None


def _pint_unit(text: str, spelled: str) -> Unit | None:
    reg = _registry()
    try:
        units = reg.parse_units(spelled)
    except Exception:  # pint raises many types (UndefinedUnitError, DefinitionSyntaxError, AttributeError, ...)
        return None
    q = reg.Quantity(1.0, units)
    dims = dict(q.dimensionality)
    names = tuple(str(n) for n in units._units)
    kind = {
        (("[length]", 1),): "length",
        (("[length]", 1), ("[mass]", 1), ("[time]", -2)): "force",
        (("[length]", 2), ("[mass]", 1), ("[time]", -2)): "moment",
        (("[time]", 1),): "time",
        (("[mass]", 1),): "mass",
        (("[length]", 1), ("[mass]", 1)): "mass_length",
    }.get(tuple(sorted(dims.items())))
    if kind == "moment" and any(e in n for n in names for e in _ENERGY):
        kind = None  # a joule is an energy, not a torque
    if not dims and names and all(n in _ANGLES for n in names):
        kind = "angle"
    if kind is None:
        return Unit(text, "other", None, str(units))
    if kind == "mass":
        factor = float(q.to("kilogram").magnitude) * KGF_N
    elif kind == "mass_length":
        factor = float(q.to("kilogram * millimeter").magnitude) * KGF_N
    else:
        factor = float(q.to(INTERNAL[kind]).magnitude)
    return Unit(text, kind, factor, str(units))


def _as_role_quantity(unit: Unit, quantity: str) -> float | None:
    if unit.quantity == quantity:
        return unit.factor
    if (unit.quantity, quantity) in (("mass", "force"), ("mass_length", "moment")):
        return unit.factor
    return None


def is_unit(text: str) -> bool:
    """Whether ``text`` reads as a unit of one of the roles or a count (brackets allowed)."""
    u = parse(text)
    # "1", "-", "#" are count units on a units row, but a channel number in "Zeit_1"
    return u is not None and u.quantity != "other" and normalise_unit(text) not in ("", "-", "1", "#")


def looks_like_unit(text: str) -> bool:
    """A unit leaffab reads or one testing machines write for other channels (``%``, ``MPa``, ``V``)."""
    if not text or not text.strip():
        return False
    return parse(text) is not None


def quantity_of(unit: str) -> str | None:
    """The role quantity a unit measures (``"kN"`` -> ``"force"``); ``"other"`` for a unit of
    another quantity (``"V"``, ``"MPa"``), None when empty or not a unit.  Mass units come back as
    ``mass`` / ``mass_length`` (the caller decides whether a weight is meant)."""
    if not unit or not unit.strip():
        return None
    u = parse(unit)
    if u is None or u.quantity == "count":
        return None
    return u.quantity


def fits(quantity: str, unit: str) -> bool:
    """Whether a column in ``unit`` can hold the role quantity ``quantity`` (an empty or unknown
    unit can; a unit of another quantity cannot)."""
    q = quantity_of(unit)
    if q is None:
        return True
    return q == quantity or (q, quantity) in (("mass", "force"), ("mass_length", "moment"))


def factor(quantity: str, unit: str) -> float | None:
    """Scale factor from ``unit`` (as written in a file) to the internal unit of ``quantity``, or
    None if unknown; an empty unit is the default of :data:`DEFAULT_UNIT`.

    >>> factor("force", "[kN]"), factor("moment", "N m"), factor("length", "")
    (1000.0, 1000.0, 1.0)
    """
    if quantity == "count":
        u = parse(unit) if unit.strip() else parse("")
        return u.factor if u is not None and u.quantity == "count" else None
    u = parse(unit if unit.strip() else DEFAULT_UNIT[quantity])
    return None if u is None else _as_role_quantity(u, quantity)
