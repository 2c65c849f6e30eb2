"""The design search (docs/model.md §11): deterministic, through the sweep engine.

1. **Coarse**: a seeded Latin hypercube over the lattice of :mod:`leaffab.designfor.space`, plus
   the stack's own design; the whole lattice when it is no larger than the sample.
2. **Reference band**: the band of the best coarse design gives the relative band widths that rank
   designs before their own bands are known (:func:`leaffab.designfor.objective.verdict`).
3. **Refinement**: from each of the best few coarse designs, a pattern search on the lattice: all
   neighbours at the current step (one variable at a time, up and down; every other PET set) are
   evaluated as one batch; the best one is taken if it ranks higher, else the steps halve, down to
   one lattice step. Ranking is lexicographic: cuts on the bed, then triggers and holds, then the
   margin, so a start that does not cut first walks towards designs that do.
4. **Bands**: the best distinct designs (by the ranking so far) get their own bands and are ranked
   by the real margin.

Ties go to the lower lattice point, so the same inputs give the same designs.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, replace

from leaffab.designfor.objective import Verdict, fails_first, proxy_widths, verdict
from leaffab.designfor.space import Space
from leaffab.sweep.evaluate import RESULT_COLUMNS, Inputs, Task, row_id

DEFAULT_SAMPLES = 48
DEFAULT_STARTS = 3
DEFAULT_MAX_EVALUATIONS = 240
"""Designs evaluated at most (without bands): about 1 s of CPU each on the prototype's size, so a
default search stays within a few minutes on two cores (benchmarks/bench_sweep.py)."""
EXTRA_BANDED = 3
"""Designs banded beyond the K written: a design whose band is wider than the reference's can drop
below one ranked lower by the proxy."""


@dataclass(frozen=True)
class Settings:
    samples: int = DEFAULT_SAMPLES
    seed: int = 0
    starts: int = DEFAULT_STARTS
    max_evaluations: int = DEFAULT_MAX_EVALUATIONS
    top: int = 3


@dataclass(frozen=True)
class Candidate:
    """An evaluated lattice point: its indices, its design values, its row and how it stands."""

    index: tuple[int, ...]
    values: dict
    row: dict
    verdict: Verdict

    def signature(self) -> str:
        """The evaluated columns (what the physics says): two designs with equal signatures are the
        same leaf to the model (say, two gaps that cut the same number of cuts)."""
        names = [n for n, _ in RESULT_COLUMNS if not n.startswith("h_") or n in ("h_star_m",)]
        return json.dumps({n: self.row.get(n) for n in names} | {"h_trigger_m": self.row.get("h_trigger_m"),
                                                                  "h_escape_m": self.row.get("h_escape_m")},
                          sort_keys=True, default=str)


@dataclass(frozen=True)
class Result:
    ranked: tuple[Candidate, ...]
    """The banded designs, best first."""
    evaluated: int
    """Distinct designs evaluated (each once, bands aside)."""
    banded: int
    widths: tuple[float, float] | None
    fails_first: str | None
    everything: tuple[Candidate, ...]
    """Every design evaluated, by the ranking with the reference widths (best first)."""


class Evaluator:
    """Evaluates lattice points through one engine, each design once; keeps every row."""

    def __init__(self, *, space: Space, base_data: dict, base_source: str | None, inputs: Inputs, engine,
                 drop_height_m: float, progress: Callable[[str], None] = lambda msg: None):
        self.space = space
        self.base_data = base_data
        self.base_source = base_source
        self.inputs = replace(inputs, band=False)
        self.engine = engine
        self.h = drop_height_m
        self.progress = progress
        self.rows: dict[str, dict] = {}
        self.values: dict[tuple, dict] = {}
        self.count = 0
        self.banded = 0

    def _task(self, index: tuple[int, ...], band: bool) -> Task:
        values = self.values.setdefault(index, self.space.values_at(index))
        inputs = replace(self.inputs, band=band)
        return Task(len(self.values), row_id(self.base_data, values, inputs), self.base_data, self.base_source,
                    tuple(values.items()), inputs)

    def rows_of(self, indices, *, band: bool = False, stage: str = "") -> list[dict]:
        from leaffab.sweep.run import evaluate_many

        tasks = [self._task(tuple(i), band) for i in indices]
        new = len({t.row_id for t in tasks if t.row_id not in self.rows})

        def progress(done, total):
            if total:
                self.progress(f"design-for: {stage} {done}/{total}")

        self.rows, computed = evaluate_many(tasks, self.engine, done=self.rows, progress=progress)
        if band:
            self.banded += computed
        else:
            self.count += computed
        assert computed == new
        return [self.rows[t.row_id] for t in tasks]

    def candidate(self, index, *, band: bool = False, widths=None) -> Candidate:
        row = self.rows_of([index], band=band)[0]
        return Candidate(tuple(index), self.values[tuple(index)], row, verdict(row, self.h, widths=widths))


def _key(c: Candidate):
    """Ranking key: larger is better; ties to the lower lattice point."""
    return (c.verdict.rank_key(), tuple(-i for i in c.index))


def nearest_index(space: Space, values: dict) -> tuple[int, ...]:
    """The lattice point nearest ``values`` (the stack's own design), variable by variable."""
    out = []
    L1 = values.get("pattern.L1_mm")
    for v in space.variables:
        target = values.get(v.key)
        if v.categorical:
            want = tuple(target) if isinstance(target, (list, tuple)) else target
            out.append(v.values.index(want) if want in v.values else 0)
            continue
        if target is None:
            out.append(0)
            continue
        if v.ratio_of is not None:
            target = target / L1
        out.append(min(range(len(v.values)), key=lambda i: (abs(v.values[i] - target), i)))
    return tuple(out)


def coarse_points(space: Space, *, samples: int, seed: int, start: tuple[int, ...]) -> list[tuple[int, ...]]:
    """The stack's own point, then a seeded Latin hypercube snapped to the lattice (or the whole
    lattice when it has no more points than ``samples``)."""
    import itertools

    dims = [len(v.values) for v in space.variables]
    if not dims:
        return [()]
    if space.size <= samples:
        return [start] + [p for p in itertools.product(*(range(d) for d in dims)) if p != start]
    from leaffab.sweep.sampling import unit_hypercube

    points = [start]
    for u in unit_hypercube(len(dims), samples, seed):
        p = tuple(min(d - 1, int(x * d)) for x, d in zip(u, dims))
        if p not in points:
            points.append(p)
    return points


def neighbours(space: Space, index: tuple[int, ...], steps: list[int]) -> list[tuple[int, ...]]:
    out = []
    for k, v in enumerate(space.variables):
        options = range(len(v.values)) if v.categorical else (index[k] - steps[k], index[k] + steps[k])
        for j in options:
            if 0 <= j < len(v.values) and j != index[k]:
                p = index[:k] + (j,) + index[k + 1:]
                if p not in out:
                    out.append(p)
    return out


def search(evaluator: Evaluator, settings: Settings, *, start_values: dict) -> Result:
    space = evaluator.space
    say = evaluator.progress
    start = nearest_index(space, start_values)
    coarse = coarse_points(space, samples=settings.samples, seed=settings.seed, start=start)
    evaluator.rows_of(coarse, stage="coarse search")

    def cands(widths):
        return [Candidate(i, evaluator.values[i], evaluator.rows[evaluator._task(i, False).row_id],
                          verdict(evaluator.rows[evaluator._task(i, False).row_id], evaluator.h, widths=widths))
                for i in evaluator.values if evaluator._task(i, False).row_id in evaluator.rows]

    # 2. the reference band, on the best coarse design that has a window
    ranked = sorted(cands(None), key=_key, reverse=True)
    widths = None
    reference = next((c for c in ranked if c.verdict.margin is not None), None)
    if reference is not None:
        banded = evaluator.candidate(reference.index, band=True)
        widths = proxy_widths(banded.row)

    # 3. refinement from the best few
    ranked = sorted(cands(widths), key=_key, reverse=True)
    starts = []
    for c in ranked:
        if c.verdict.margin is None or len(starts) >= settings.starts:
            continue
        if all(c.signature() != s.signature() for s in starts):
            starts.append(c)
    for n, first in enumerate(starts, 1):
        current = first
        steps = [1 if v.categorical else max(1, len(v.values) // 8) for v in space.variables]
        while evaluator.count < settings.max_evaluations:
            around = neighbours(space, current.index, steps)
            budget = settings.max_evaluations - evaluator.count
            fresh = [p for p in around if evaluator._task(p, False).row_id not in evaluator.rows]
            if len(fresh) > budget:
                around = [p for p in around if p not in fresh[budget:]]
            evaluator.rows_of(around, stage=f"refining from design {n} of {len(starts)}")
            best = max((Candidate(p, evaluator.values[p], r, verdict(r, evaluator.h, widths=widths))
                        for p, r in zip(around, evaluator.rows_of(around))), key=_key, default=None)
            if best is not None and _key(best) > _key(current):
                current = best
                continue
            if all(s == 1 for s in steps):
                break
            steps = [max(1, s // 2) for s in steps]

    # 4. bands for the best distinct designs
    ranked = sorted(cands(widths), key=_key, reverse=True)
    chosen: list[Candidate] = []
    for c in ranked:
        if len(chosen) >= settings.top + EXTRA_BANDED:
            break
        if all(c.signature() != s.signature() for s in chosen):
            chosen.append(c)
    say(f"design-for: bands of the best {len(chosen)} designs")
    evaluator.rows_of([c.index for c in chosen], band=True, stage="bands")
    final = sorted((evaluator.candidate(c.index, band=True) for c in chosen), key=_key, reverse=True)
    everything = tuple(ranked)
    return Result(tuple(final), evaluator.count, evaluator.banded, widths,
                  fails_first([c.verdict for c in everything] + [c.verdict for c in final]), everything)
