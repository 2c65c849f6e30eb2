"""Window ends over the fitted inputs: simulated on a few values, interpolated between them
(docs/model.md §10).

Each simulated window takes about a second, a fit asks for the ends thousands of times, and the ends
are smooth in the inputs, so they are simulated on nodes and interpolated: monotone piecewise-cubic
(PCHIP) along one input, on a tensor grid for several. The interpolated quantity is the reciprocal
``1 / h`` of each end, so that "no escape below the search limit" (h = inf) is the value 0 and an end
that runs off to infinity joins the finite ones without a jump to a made-up height.

:class:`WindowSource` memoises every simulated window of one run, so a value simulated for the
default choice or an earlier refinement is never simulated again, and runs a batch on several
processes when asked.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
from dataclasses import dataclass, field

import numpy as np

from leaffab.dropfit.adapter import Ball, Ends, ModelInputs, window_ends


def _init_worker(debug: bool) -> None:
    """Worker processes leave Ctrl-C to the parent (which stops the pool) and stay quiet."""
    import signal
    import warnings

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if not debug:
        warnings.simplefilter("ignore")


def _work(task):
    inputs, ball, values = task
    return window_ends(inputs, ball, dict(values))


def default_jobs() -> int:
    """Processes for a batch of windows: the machine's cores, at most 2 (the project's machines have 2)."""
    return max(1, min(2, os.cpu_count() or 1))


@dataclass(eq=False)
class WindowSource:
    """Simulated window ends of one run, memoised by (ball, values).

    ``progress(done, total)`` is called as each simulated window of a batch completes.
    """

    inputs: ModelInputs
    jobs: int = 1
    progress: object = None
    memo: dict = field(default_factory=dict)
    runs: int = 0

    @staticmethod
    def key(ball: Ball, values: dict[str, float]) -> tuple:
        return ball, tuple(sorted((k, round(float(v), 12)) for k, v in values.items()))

    @property
    def simulated(self) -> int:
        """Windows simulated so far by this source."""
        return self.runs

    def many(self, tasks) -> list[Ends]:
        """Ends for each (ball, values) of ``tasks``, simulating only those not seen before."""
        keys = [self.key(b, v) for b, v in tasks]
        todo = list(dict.fromkeys(k for k in keys if k not in self.memo))
        total = len(todo)
        self.runs += total
        if todo:
            if self.progress:
                self.progress(0, total)
            if self.jobs > 1 and total > 1:
                self._parallel(todo)
            else:
                for i, k in enumerate(todo, 1):
                    self.memo[k] = window_ends(self.inputs, k[0], dict(k[1]))
                    if self.progress:
                        self.progress(i, total)
        return [self.memo[k] for k in keys]

    def _parallel(self, todo) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        debug = bool(os.environ.get("LEAFFAB_DEBUG"))
        ctx = multiprocessing.get_context("spawn")  # direct children: their CPU time is accounted, no fork of a threaded process
        pool = ProcessPoolExecutor(max_workers=min(self.jobs, len(todo)), mp_context=ctx,
                                   initializer=_init_worker, initargs=(debug,))
        try:
            futures = {pool.submit(_work, (self.inputs, k[0], k[1])): k for k in todo}
            for i, fut in enumerate(as_completed(futures), 1):
                self.memo[futures[fut]] = fut.result()
                if self.progress:
                    self.progress(i, len(todo))
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    def one(self, ball: Ball, values: dict[str, float]) -> Ends:
        return self.many([(ball, values)])[0]


def _reciprocal(h_m: float | None) -> float:
    return 0.0 if h_m is None else 1.0 / h_m


def _height_mm(u) -> np.ndarray:
    u = np.asarray(u, float)
    with np.errstate(divide="ignore"):
        return np.where(u > 0, 1000.0 / np.where(u > 0, u, 1.0), np.inf)


@dataclass(frozen=True, eq=False)
class EndsTable:
    """Window ends of each ball on a grid of the fitted inputs.

    ``axes[j]`` are the node values of ``names[j]`` (sorted; one axis may be irregular);
    ``ut``, ``ue`` are ``1 / h_trigger`` and ``1 / h_escape`` (1/m, 0 for none), shape
    ``(balls, *grid)``; ``limit_m`` the escape search limit of each node.
    """

    names: tuple[str, ...]
    axes: tuple[np.ndarray, ...]
    balls: tuple[Ball, ...]
    ut: np.ndarray
    ue: np.ndarray
    limit_m: np.ndarray

    @functools.cached_property
    def _interpolants(self) -> dict:
        """One interpolant per (end, ball), built once."""
        from scipy.interpolate import PchipInterpolator, RegularGridInterpolator

        out = {}
        for which, values in (("t", self.ut), ("e", self.ue)):
            for b in range(len(self.balls)):
                if len(self.axes) == 1:
                    x = self.axes[0]
                    out[which, b] = (lambda th, v=float(values[b][0]): np.full(len(th), v)) if len(x) == 1 else \
                        PchipInterpolator(x, values[b], extrapolate=True)
                else:
                    # cubic (a tensor spline, fast) rather than pchip, whose grid version costs ~0.2 ms a point
                    method = "cubic" if all(len(a) >= 4 for a in self.axes) else "linear"
                    out[which, b] = RegularGridInterpolator(self.axes, values[b], method=method)
        return out

    def _interp(self, which: str, theta: np.ndarray) -> np.ndarray:
        theta = np.atleast_2d(np.asarray(theta, float))
        lo = np.array([a[0] for a in self.axes])
        hi = np.array([a[-1] for a in self.axes])
        theta = np.clip(theta, lo, hi)
        out = np.empty((len(self.balls), theta.shape[0]))
        for b in range(len(self.balls)):
            f = self._interpolants[which, b]
            out[b] = f(theta[:, 0]) if len(self.axes) == 1 else f(theta)
        return np.maximum(out, 0.0)

    def ends_mm(self, theta) -> tuple[np.ndarray, np.ndarray]:
        """(h_trigger, h_escape) in mm, shape (balls, points), at each row of ``theta`` (points, k);
        inf where there is none. An escape end below the trigger end is raised to it."""
        t = _height_mm(self._interp("t", theta))
        e = _height_mm(self._interp("e", theta))
        return t, np.maximum(e, t)

    def limit_mm(self, ball_index: int = 0) -> float:
        return float(np.max(self.limit_m[ball_index])) * 1000.0

    def nodes(self) -> list[tuple[float, ...]]:
        return list(itertools.product(*(a.tolist() for a in self.axes)))

    def to_json_dict(self) -> dict:
        """The nodes and their simulated ends (null: none found), as FIT.json stores them."""
        def end(u):
            return [None if x <= 0 else 1.0 / x for x in np.asarray(u, float).ravel().tolist()]

        return {"params": list(self.names), "axes": [a.tolist() for a in self.axes],
                "balls": [{"ball_mass_g": b.mass_g, "ball_radius_mm": b.radius_mm,
                           "h_trigger_m": end(self.ut[i]), "h_escape_m": end(self.ue[i]),
                           "escape_search_limit_m": np.asarray(self.limit_m[i]).ravel().tolist()}
                          for i, b in enumerate(self.balls)]}


def tabulate(source: WindowSource, names: tuple[str, ...], axes, balls: tuple[Ball, ...]) -> EndsTable:
    """Simulate every node of the grid ``axes`` (one array of values per name) for every ball."""
    axes = tuple(np.unique(np.asarray(a, float)) for a in axes)
    nodes = list(itertools.product(*(a.tolist() for a in axes)))
    tasks = [(b, dict(zip(names, node))) for b in balls for node in nodes]
    ends = source.many(tasks)
    shape = (len(balls), *(len(a) for a in axes))
    ut = np.array([_reciprocal(e.h_trigger_m) for e in ends]).reshape(shape)
    ue = np.array([_reciprocal(e.h_escape_m) for e in ends]).reshape(shape)
    lim = np.array([e.escape_limit_m for e in ends]).reshape(shape)
    return EndsTable(tuple(names), axes, tuple(balls), ut, ue, lim)


def table_from_json(obj: dict) -> EndsTable:
    """The table FIT.json stores (see :meth:`EndsTable.to_json_dict`)."""
    names = tuple(obj["params"])
    axes = tuple(np.asarray(a, float) for a in obj["axes"])
    shape = tuple(len(a) for a in axes)
    balls, ut, ue, lim = [], [], [], []
    for b in obj["balls"]:
        balls.append(Ball(float(b["ball_mass_g"]), float(b["ball_radius_mm"])))
        ut.append(np.array([_reciprocal(h) for h in b["h_trigger_m"]]).reshape(shape))
        ue.append(np.array([_reciprocal(h) for h in b["h_escape_m"]]).reshape(shape))
        lim.append(np.asarray(b["escape_search_limit_m"], float).reshape(shape))
    return EndsTable(names, axes, tuple(balls), np.array(ut), np.array(ue), np.array(lim))


def initial_axis(lo: float, hi: float, *, points: int, anchors=()) -> np.ndarray:
    """``points`` evenly spaced nodes over [lo, hi] and the ``anchors`` (values already simulated)."""
    base = np.linspace(lo, hi, points)
    extra = [a for a in anchors if lo <= a <= hi and np.min(np.abs(base - a)) > 1e-3 * (hi - lo)]
    return np.unique(np.concatenate([base, np.asarray(extra, float)]))


def grid_points_per_axis(k: int) -> int:
    """Nodes per input for a grid of k inputs (one input: 6 evenly spaced, refined near the fit)."""
    return {1: 6, 2: 5}.get(k, 4)


def refine_axis(axis: np.ndarray, wanted: np.ndarray, *, min_width: float, limit: int) -> list[float]:
    """Midpoints of the node intervals that hold any of ``wanted`` (values where the fit needs the
    ends accurately), widest first, at most ``limit``; none narrower than ``min_width``."""
    cells = set()
    for w in np.atleast_1d(wanted):
        i = int(np.clip(np.searchsorted(axis, w) - 1, 0, len(axis) - 2))
        cells.add(i)
    cand = sorted(((axis[i + 1] - axis[i], i) for i in cells if axis[i + 1] - axis[i] > min_width), reverse=True)
    return [0.5 * (axis[i] + axis[i + 1]) for _, i in cand[:limit]]


def isfinite_or_none(x: float) -> float | None:
    return x if math.isfinite(x) else None
