"""Split a cyclic test into cycles and find each cycle's loading branch (docs/model.md §7).

The loading branch is the run from a cycle's least to its greatest compression. Cycles come from
the machine's cycle column when there is one, otherwise from the turning points of the
compression: a running extreme becomes a turning point once the motion goes back from it by more
than a hysteresis of a few noise standard deviations, and a reversal then counts only when its
swing is at least :data:`REVERSAL_SHARE` of the larger neighbouring swing. The hysteresis is
relative to the local amplitude, not to the whole file's range, so cycles of growing amplitude and
partial unloading (reloading from half the peak) are counted, and noise or a dwell's jitter is not.
Glitches of one or two rows are removed before (:func:`glitch_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REVERSAL_SHARE = 0.2
"""A reversal counts when the motion goes back by at least this share of the larger neighbouring
swing (a partial unloading to half the peak is a reversal; a dwell's jitter is not)."""
_NOISE_SIGMAS = 8.0
"""First hysteresis: a turning point must stand out of the noise by this many standard deviations."""
GLITCH_ROWS = 2
"""Runs of at most this many rows that leave the motion and come back are glitches."""
_GLITCH_STEPS = 10.0
_GLITCH_RANGE = 0.02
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


def noise_sigma(x: np.ndarray) -> float:
    """Standard deviation of white noise on a piecewise-smooth signal (second differences, median
    absolute deviation: ``var(second diff) = 6 sigma^2``)."""
    if x.size < 3:
        return 0.0
    d2 = np.diff(x, 2)
    return float(1.482602218505602 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0))


def glitch_rows(x: np.ndarray) -> np.ndarray:
    """Rows of ``x`` that jump away from their neighbours and back within :data:`GLITCH_ROWS` rows
    (a dropped sample, a one-row spike): more than ten typical steps and 2 % of the range away from
    the running median of five rows, in a run of at most two rows."""
    n = x.size
    if n < 7:
        return np.zeros(n, bool)
    from numpy.lib.stride_tricks import sliding_window_view

    med = np.empty(n)
    med[2:-2] = np.median(sliding_window_view(x, 5), axis=1)
    med[:2], med[-2:] = med[2], med[-3]
    dev = np.abs(x - med)
    step = float(np.median(np.abs(np.diff(x))))
    lo, hi = np.percentile(x, [1, 99])
    bad = dev > max(_GLITCH_STEPS * step, _GLITCH_RANGE * (hi - lo), _NOISE_SIGMAS * noise_sigma(x), 1e-300)
    if not bad.any():
        return bad
    edges = np.flatnonzero(np.diff(np.concatenate(([0], bad.astype(np.int8), [0]))))
    for a, b in zip(edges[::2], edges[1::2]):
        if b - a > GLITCH_ROWS:
            bad[a:b] = False  # a longer excursion is motion, not a glitch
    return bad


def _zigzag(x: np.ndarray, h: float) -> list[int]:
    """Alternating extrema of ``x``: a running extreme is kept once ``x`` goes back by more than
    ``h``; the first row and the last running extreme close the list."""
    v = x.tolist()
    n = len(v)
    ext = [0]
    i_max = i_min = 0
    trend = 0
    for i in range(1, n):
        xi = v[i]
        if trend > 0:
            if xi > v[i_max]:
                i_max = i
            elif xi < v[i_max] - h:
                ext.append(i_max)
                trend, i_min = -1, i
        elif trend < 0:
            if xi < v[i_min]:
                i_min = i
            elif xi > v[i_min] + h:
                ext.append(i_min)
                trend, i_max = 1, i
        else:
            if xi > v[i_max]:
                i_max = i
            if xi < v[i_min]:
                i_min = i
            if xi > v[i_min] + h:
                trend, i_max = 1, i
                if i_min != 0:
                    ext[0] = i_min
            elif xi < v[i_max] - h:
                trend, i_min = -1, i
                if i_max != 0:
                    ext[0] = i_max
    last = i_max if trend > 0 else i_min if trend < 0 else None
    if last is not None and last != ext[-1]:
        ext.append(last)
    return ext


def turning_points(x: np.ndarray) -> list[int]:
    """Row indices of the turning points of ``x`` (alternating minima and maxima, the first row
    first), with swings smaller than :data:`REVERSAL_SHARE` of their larger neighbour merged away."""
    if x.size < 2:
        return [0] if x.size else []
    span = float(np.max(x) - np.min(x))
    if span <= 0:
        return [0]
    ext = _zigzag(x, max(_NOISE_SIGMAS * noise_sigma(x), 1e-9 * span))
    while len(ext) > 2:
        vals = x[ext]
        sw = np.abs(np.diff(vals))
        neigh = np.maximum(np.concatenate(([0.0], sw[:-1])), np.concatenate((sw[1:], [0.0])))
        rel = sw / np.where(neigh > 0, neigh, np.inf)
        i = int(np.argmin(rel))
        if rel[i] >= REVERSAL_SHARE:
            break
        if i == 0:
            del ext[0]
        elif i == len(sw) - 1:
            del ext[-1]
        else:  # drop the small swing; of each pair of like extrema keep the more extreme
            a, b, c, d = ext[i - 1], ext[i], ext[i + 1], ext[i + 2]
            rising = x[b] > x[a]  # b is a maximum, c a minimum
            keep_max = (b if x[b] >= x[d] else d) if rising else (a if x[a] >= x[c] else c)
            keep_min = (c if x[c] <= x[a] else a) if rising else (b if x[b] <= x[d] else d)
            ext[i - 1:i + 3] = [keep_min, keep_max] if rising else [keep_max, keep_min]
    return ext


def from_reversals(compression: np.ndarray) -> list[Cycle]:
    """Cycles between the valleys of ``compression`` (larger = more loaded), numbered from 1.

    A cycle is its rise from a valley to the next peak; it is complete when the motion turns back
    after the peak. A record that starts loaded has no loading branch before its first valley.
    """
    ext = turning_points(compression)
    if len(ext) < 2:
        return []
    cycles = []
    k = 0 if compression[ext[1]] > compression[ext[0]] else 1  # ext[k] is the first valley
    while k + 1 < len(ext):
        v, p = ext[k], ext[k + 1]
        cycles.append(Cycle(len(cycles) + 1, v, p, k + 2 < len(ext)))
        k += 2
    return cycles


def reversals_within(x: np.ndarray, start: int, stop: int) -> int:
    """How many times the motion turns back between rows ``start`` and ``stop`` (inclusive) by more
    than :data:`REVERSAL_SHARE` of the rise: 0 for a clean loading branch."""
    seg = x[start:stop + 1]
    if seg.size < 3:
        return 0
    ext = turning_points(seg)
    rise = float(seg.max() - seg.min())
    sw = np.abs(np.diff(seg[ext]))
    return int(np.sum(sw[:-1] >= REVERSAL_SHARE * rise)) if len(sw) > 1 else 0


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
