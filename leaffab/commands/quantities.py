"""One unit convention for the command line: lengths and heights in mm, masses in g.

Every length, height or mass option takes a bare number in its documented unit (``--height 360``)
or a quantity with its unit (``--height 360mm``, ``0.36m``, ``36cm``, ``--ball-mass 22.3g``,
``0.0223kg``). The unit is read by pint, the units library the test-data readers use
(:mod:`leaffab.readers.units`); it is loaded only when a unit is written, so a bare number costs
nothing.

A bare number outside the option's range, or one that only makes sense in the unit people often
write instead (a drop height of at most 10, which reads as metres; a ball of less than 1, which
reads as kilograms), is refused with the reading that fits: ``--height 0.36: a drop height is in
mm; did you mean 0.36 m (360 mm)? Write 360 or 0.36m``. Written with its unit, every value in the
range is taken as it stands (``--height 5mm``).
"""

from __future__ import annotations

import argparse
import math
import re
from dataclasses import dataclass

_NUMBER_UNIT = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(\S.*?)?\s*$")

DIMENSION = {"mm": "[length]", "g": "[mass]"}
"""pint's dimension of each documented unit."""

READINGS = {"mm": (("m", 1000.0), ("cm", 10.0)), "g": (("kg", 1000.0), ("mg", 0.001))}
"""Units a bare number is often meant in instead of the documented one, with their factor to it,
in the order a hint tries them."""

KIND = {"mm": "length", "g": "mass"}
EXAMPLES = {"mm": "360mm, 0.36m", "g": "22.3g, 0.0223kg"}


class QuantityError(ValueError):
    """A value that is no quantity of the option's kind, or outside its range."""


def _registry():
    from leaffab.readers.units import unit_registry

    return unit_registry()


def parse_quantity(text: str, unit: str) -> tuple[float, bool]:
    """(value in ``unit``, whether a unit was written) of ``text``: a bare number is in ``unit``
    (``"mm"`` or ``"g"``), a number with a unit is converted by pint.

    >>> parse_quantity("360", "mm"), parse_quantity(" 0.36 m", "mm"), parse_quantity("22.3g", "g")
    ((360.0, False), (360.0, True), (22.3, True))
    """
    try:
        bare = float(text)
    except (TypeError, ValueError):
        bare = 0.0
    if not math.isfinite(bare):
        raise QuantityError(f"expected a finite number, got {text[:40]!r}")
    m = _NUMBER_UNIT.match(text or "")
    if m is None:
        raise QuantityError(f"expected a number in {unit} or a quantity with its unit (e.g. {EXAMPLES[unit]}), "
                            f"got {text[:40]!r}")
    number = float(m.group(1))
    if not math.isfinite(number):
        raise QuantityError(f"expected a finite number, got {text[:40]!r}")
    written = m.group(2)
    if not written:
        return number, False
    import pint

    reg = _registry()
    try:
        q = reg.Quantity(number, reg.parse_units(written))
        value = float(q.to(unit).magnitude)
    except pint.DimensionalityError:
        raise QuantityError(f"{written!r} is not a unit of {KIND[unit]} (e.g. {unit}, "
                            f"{', '.join(u for u, _ in READINGS[unit])})") from None
    except (pint.UndefinedUnitError, pint.PintError, AttributeError, TypeError, ValueError, AssertionError):
        raise QuantityError(f"{written!r} is not a unit pint knows (e.g. {unit}, "
                            f"{', '.join(u for u, _ in READINGS[unit])})") from None
    if not math.isfinite(value):
        raise QuantityError(f"expected a finite quantity, got {text[:40]!r}")
    return value, True


@dataclass(frozen=True)
class Range:
    """Where an option's value may lie, in its unit; ``bare_above``: a bare number must exceed
    this (a smaller one reads as the other unit: :data:`READINGS`)."""

    unit: str
    minimum: float | None = None
    maximum: float | None = None
    minimum_exclusive: bool = False
    maximum_exclusive: bool = False
    bare_above: float | None = None

    def holds(self, v: float) -> bool:
        if self.minimum is not None and (v < self.minimum or (self.minimum_exclusive and v == self.minimum)):
            return False
        if self.maximum is not None and (v > self.maximum or (self.maximum_exclusive and v == self.maximum)):
            return False
        return True

    def broken(self, v: float) -> str:
        """The bound ``v`` breaks, as the design loader words it (``>= 0.001 g``)."""
        if self.minimum is not None and (v < self.minimum or (self.minimum_exclusive and v == self.minimum)):
            return ("> " if self.minimum_exclusive else ">= ") + f"{self.minimum:g} {self.unit}"
        return ("< " if self.maximum_exclusive else "<= ") + f"{self.maximum:g} {self.unit}"


def did_you_mean(number: float, rng: Range) -> str | None:
    """The reading of a bare ``number`` in another unit that falls in ``rng``, as a hint.

    >>> did_you_mean(0.36, Range("mm", 0, 10000, minimum_exclusive=True, bare_above=10))
    'did you mean 0.36 m (360 mm)? Write 360 or 0.36m'
    """
    for other, factor in READINGS[rng.unit]:
        v = number * factor
        if rng.holds(v) and (rng.bare_above is None or v > rng.bare_above):
            return f"did you mean {number:g} {other} ({v:g} {rng.unit})? Write {v:g} or {number:g}{other}"
    return None


def check(text: str, rng: Range, what: str) -> float:
    """The value of ``text`` in ``rng.unit``, or :class:`QuantityError` saying what was expected
    (and the reading that fits, for a bare number)."""
    value, written = parse_quantity(text, rng.unit)
    if not written and rng.bare_above is not None and value <= rng.bare_above and rng.holds(value):
        hint = did_you_mean(value, rng)
        raise QuantityError(f"{what} is in {rng.unit}: a bare {value:g} reads as {value:g} {rng.unit}; "
                            + (f"{hint} (or {value:g}{rng.unit} if you mean {value:g} {rng.unit})" if hint else
                               f"write {value:g}{rng.unit} if you mean {value:g} {rng.unit}"))
    if not rng.holds(value):
        hint = did_you_mean(value, rng) if not written else None
        # the value as given (repr: "got 10" is never printed for 10.000001), as the loader shows it
        raise QuantityError(f"must be {rng.broken(value)}, got {value!r} {rng.unit} (the range of {what})"
                            + (f"; {hint}" if hint else ""))
    return value


def option(rng: Range, what: str, flag: str):
    """argparse ``type`` of a length, height or mass option: :func:`check` with ``rng``."""

    def parse(text: str) -> float:
        try:
            return check(text, rng, what)
        except QuantityError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = flag  # argparse names the type in "invalid <type> value"
    return parse


MAX_DROP_MM = 10_000.0
"""Highest drop height the commands accept (the drop model refuses heights above 10 m)."""

DROP_HEIGHT = Range("mm", 0.0, MAX_DROP_MM, minimum_exclusive=True, bare_above=10.0)
"""A drop height: in (0, 10 m]; a bare number up to 10 reads as metres (the unit these options had
before they took mm)."""


def drop_height(flag: str, what: str = "a drop height"):
    """argparse ``type`` of a drop-height option (mm; ``360``, ``360mm``, ``0.36m``)."""
    return option(DROP_HEIGHT, what, flag)


BALL_BARE_ABOVE_G = 0.5
"""A bare ball mass must exceed this many grams: ``--ball-mass 0.0223`` is a mass in kg."""


def schema_range(section: str, key: str, *, bare_above: float | None = None) -> Range:
    """The range of the design key ``[section] key`` (the schema's one declaration), in its unit."""
    from leaffab.design.schema import SECTIONS_BY_NAME

    k = SECTIONS_BY_NAME[section].key(key)
    return Range(k.unit, k.minimum, k.maximum, k.minimum_exclusive, k.maximum_exclusive, bare_above)


def design_option(section: str, key: str, flag: str, *, bare_above: float | None = None, what: str | None = None):
    """argparse ``type`` of an option that sets or stands for the design value ``[section] key``:
    its unit and range, so the option takes what the design file takes (with a unit, too)."""

    def parse(text: str) -> float:
        rng = schema_range(section, key, bare_above=bare_above)
        try:
            return check(text, rng, what or f"[{section}] {key}")
        except QuantityError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = flag
    return parse


def length_option(flag: str, what: str, *, minimum: float | None = None, minimum_exclusive: bool = False):
    """argparse ``type`` of a length option in mm with only a lower bound (``--min-gap``, ``--offset-mm``)."""
    return option(Range("mm", minimum, None, minimum_exclusive), what, flag)


def lengths(text: str, rng: Range, what: str, flag: str) -> tuple[float, ...]:
    """Comma-separated lengths (``--gaps 5,8,11.5`` or ``5mm,0.8cm``), each as :func:`check`."""
    from leaffab.errors import LeaffabError

    parts = [t for t in text.split(",") if t.strip()]
    if not parts:
        raise LeaffabError(f"{flag} {text!r}: expected comma-separated lengths in mm, e.g. 8,11.5,15")
    out = []
    for t in parts:
        try:
            out.append(check(t, rng, what))
        except QuantityError as exc:
            item = "" if str(exc).startswith("must be ") else f"{t.strip()}: "  # a range message names the value
            raise LeaffabError(f"{flag} {text}: {item}{exc}") from None
    return tuple(out)
