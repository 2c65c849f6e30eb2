"""Split a cyclic test into cycles and find each cycle's loading branch.

The loading branch is the run from a cycle's least to its greatest compression. Cycles come from
the machine's cycle column when there is one, otherwise from the reversals of the compression,
found with a Schmitt trigger (two thresholds far apart), so that noise cannot fake a reversal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Schmitt trigger levels, as fractions of the compression range: far apart, so noise never toggles.
_LOW, _HIGH = 0.3, 0.7
# A cycle is complete when its loading rises at least this share of the median cycle's rise
_COMPLETE_RISE = 0.9


@dataclass(frozen=True)
class Cycle:
    """One cycle: its number, the loading branch ``start..peak`` (inclusive row indices) and whether
    it is complete (loaded fully and unloaded again)."""

    number: int
    start: int
    peak: int
    complete: bool

    @property
    def loading(self) -> slice:
        return slice(self.start, self.peak + 1)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) of each run of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def from_reversals(compression: np.ndarray) -> list[Cycle]:
    """Cycles between valleys of ``compression`` (larger = more loaded), numbered from 1.

    The last cycle is incomplete when no valley follows its peak or when the record stops after
    the compression has risen out of the low band again.
    """
    lo, hi = np.percentile(compression, [1, 99])
    amp = hi - lo
    if amp <= 0:
        return []
    state = np.zeros(compression.size, np.int8)
    state[compression > lo + _HIGH * amp] = 1
    state[compression < lo + _LOW * amp] = -1
    defined = np.flatnonzero(state)
    # hold the last state through the band between the thresholds (forward fill)
    fill = np.maximum.accumulate(np.where(state != 0, np.arange(state.size), -1))
    filled = np.where(fill >= 0, state[np.maximum(fill, 0)], state[defined[0]] if defined.size else -1)
    turns: list[tuple[str, int]] = []
    for kind, level in (("V", -1), ("P", 1)):
        for a, b in _runs(filled == level):
            seg = compression[a:b]
            turns.append((kind, a + int(np.argmin(seg) if kind == "V" else np.argmax(seg))))
    turns.sort(key=lambda t: t[1])
    if turns and turns[0][0] == "P":  # record starts loaded: the first loading branch starts at row 0
        turns.insert(0, ("V", 0))
    cycles = []
    for i in range(0, len(turns) - 1, 2):
        (_, v), (_, p) = turns[i], turns[i + 1]
        if compression[p] - compression[v] < (_HIGH - _LOW) * amp:
            continue  # a record that starts loaded and only falls has no loading branch
        complete = i + 2 < len(turns)
        cycles.append(Cycle(len(cycles) + 1, v, p, complete))
    if len(turns) % 2 == 1 and turns:
        v = turns[-1][1]
        # a rise that leaves the low band after the last valley is a cycle cut short
        if compression[v:].max() > lo + _LOW * amp:
            cycles.append(Cycle(len(cycles) + 1, v, v + int(np.argmax(compression[v:])), False))
    return cycles


def cycle_labels(cycle: np.ndarray) -> tuple[np.ndarray, bool]:
    """Integer cycle numbers of a cycle column, and whether it counts half cycles.

    Bluehill counts half cycles (0, 0.5, 1, 1.5, ...): a cycle is then [n, n + 1), numbered n + 1,
    so that loading (n .. n + 0.5) and unloading (n + 0.5 .. n + 1) stay together; rounding would
    put 0.5 with 0 but 1.5 with 2 (round half to even) and group the halves unevenly.
    """
    frac = np.abs(cycle - np.rint(cycle))
    if np.any(frac > 1e-6):
        return np.floor(cycle + 1e-9).astype(np.int64) + 1, True
    return np.rint(cycle).astype(np.int64), False


def from_cycle_column(compression: np.ndarray, cycle: np.ndarray) -> list[Cycle]:
    """Cycles as the machine numbered them: one per run of equal values in the cycle column."""
    labels, _half = cycle_labels(cycle)
    bounds = np.concatenate(([0], np.flatnonzero(np.diff(labels)) + 1, [labels.size]))
    raw = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        seg = compression[a:b]
        p = int(np.argmax(seg))
        v = int(np.argmin(seg[: p + 1]))
        if p > v:  # a run that only falls (a record starting at its peak) is no cycle
            raw.append((int(labels[a]), a + v, a + p, seg[p] - seg[v], seg[p] - seg[p:].min()))
    if not raw:
        return []
    median_rise = float(np.median([r[3] for r in raw]))
    cycles = []
    for i, (num, v, p, rise, fall) in enumerate(raw):
        complete = rise >= _COMPLETE_RISE * median_rise and rise > 0
        if i == len(raw) - 1:
            complete = complete and fall >= 0.5 * rise
        cycles.append(Cycle(num, v, p, complete))
    return cycles


def split_cycles(compression: np.ndarray, cycle: np.ndarray | None, *,
                 source: str = "column") -> tuple[list[Cycle], list[str], str]:
    """Cycles of the test, notes about how they were found, and how (``source`` for a cycle column:
    ``column`` or ``labels``; else ``reversals``).

    Uses the cycle column when there is one and it numbers more than one cycle (a constant column
    is a machine that does not count cycles); otherwise the reversals of the compression.
    """
    notes: list[str] = []
    if cycle is not None and np.unique(cycle_labels(cycle)[0]).size > 1:
        if cycle_labels(cycle)[1]:
            notes.append("the cycle column counts half cycles (0, 0.5, 1, ...); cycle n is the count from n - 1 to n")
        return from_cycle_column(compression, cycle), notes, source
    cycles = from_reversals(compression)
    if cycle is not None and len(cycles) > 1:
        notes.append("the cycle column holds one value only; cycles were found from the displacement reversals")
    return cycles, notes, "reversals"
