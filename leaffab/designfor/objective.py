"""What ``design-for`` asks of a design and how it ranks them (docs/model.md §11).

Requirements, in order: **the bed** (it cuts on the bed: ``cuts``), **the barrier** (it is bistable
and a drop from the height h triggers it: ``h_trigger <= h``), **the hold** (it keeps the object:
``h < h_escape``). The objective is the margin in units of the window's band,

    margin = min((h - h_trigger) / b_trigger, (h_escape - h) / b_escape)

with ``b`` the half of each end's band that faces the drop height (the band above h_trigger, the
band below h_escape; for a symmetric band, its half-width): how many of them the height may move,
or the window's nearer end move towards it, before the outcome changes. Without an h_escape up to the
search limit (3 h_trigger) the limit stands in for it, with the trigger band's relative width; the
margin is then a lower bound.

Before the bands are computed (they cost several windows each), designs are ranked by the same
margin with each band taken as the window's end times a relative width measured once on a
reference design (:func:`proxy_widths`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

REQUIREMENTS = ("the bed", "the barrier", "the hold")


@dataclass(frozen=True)
class Verdict:
    """How one evaluated design stands: the first requirement it fails (None: all met), its margin
    and the two terms of it (None without a window), and whether the margin used real bands."""

    fails: str | None
    margin: float | None
    trigger_term: float | None
    escape_term: float | None
    banded: bool

    @property
    def tier(self) -> int:
        """3 all met, 2 cuts with a window, 1 cuts without, 0 does not cut."""
        if self.fails is None:
            return 3
        if self.fails == "the bed":
            return 0
        return 2 if self.margin is not None else 1

    def rank_key(self) -> tuple:
        """Larger is better: met requirements first, then the margin; a design that does not cut is
        still ranked by its margin, to name the closest design when none cuts."""
        cuts = self.fails != "the bed"
        return (self.fails is None, cuts, self.margin is not None, -math.inf if self.margin is None else self.margin)


def escape_end(row) -> tuple[float | None, bool]:
    """(h_escape or the search limit standing in for it, whether it is the limit)."""
    if row.get("h_escape_m") is not None:
        return row["h_escape_m"], False
    return row.get("escape_limit_m"), True


def band_halfwidths(row) -> tuple[float, float] | None:
    """(b_trigger, b_escape): the part of the trigger band above h_trigger and of the escape band
    below h_escape, the halves that face a drop height inside the window; None when the row has no
    trigger band."""
    hi = row.get("h_trigger_band_hi_m")
    if hi is None:
        return None
    bt = hi - row["h_trigger_m"]
    elo = row.get("h_escape_band_lo_m")
    if elo is not None and row.get("h_escape_m") is not None:
        be = row["h_escape_m"] - elo
    else:
        limit, _ = escape_end(row)
        be = bt / row["h_trigger_m"] * limit
    return bt, be


def proxy_widths(row) -> tuple[float, float] | None:
    """Relative band widths (b_trigger / h_trigger, b_escape / h_escape) of a banded row."""
    halves = band_halfwidths(row)
    if halves is None:
        return None
    top, _ = escape_end(row)
    return halves[0] / row["h_trigger_m"], halves[1] / top


DEFAULT_RELATIVE_WIDTHS = (0.05, 0.05)
"""Relative band widths used for ranking until one band is known (only the ratio of the two and
the order of designs matter there; a GUESS of 5 % each)."""


def verdict(row, drop_height_m: float, *, widths: tuple[float, float] | None = None) -> Verdict:
    """The row judged at ``drop_height_m``: with its own bands when it has them, else with
    ``widths`` (relative to each end) standing in for them."""
    if not row.get("cuts"):
        fails = "the bed"
    else:
        fails = None
    h_t = row.get("h_trigger_m")
    if h_t is None:
        return Verdict(fails or "the barrier", None, None, None, False)
    top, _ = escape_end(row)
    halves = band_halfwidths(row)
    banded = halves is not None and halves[0] > 0 and halves[1] > 0
    if banded:
        bt, be = halves
    else:
        rt, re_ = widths or DEFAULT_RELATIVE_WIDTHS
        bt, be = rt * h_t, re_ * top
    trigger_term = (drop_height_m - h_t) / bt
    escape_term = (top - drop_height_m) / be
    margin = min(trigger_term, escape_term)
    if fails is None:
        if drop_height_m < h_t:
            fails = "the barrier"
        elif drop_height_m >= top:
            fails = "the hold"
    return Verdict(fails, margin, trigger_term, escape_term, banded)


def fails_first(verdicts) -> str | None:
    """The first requirement, in the order bed, barrier, hold, that no design meets together with
    the ones before it; None when some design meets all three."""
    verdicts = list(verdicts)
    passed = [v for v in verdicts if v.fails != "the bed"]
    if not passed:
        return "the bed"
    passed = [v for v in passed if v.fails != "the barrier"]
    if not passed:
        return "the barrier"
    if not any(v.fails is None for v in passed):
        return "the hold"
    return None
