"""Maximum-likelihood fit of drop-model inputs to the user's drops, with profile-likelihood
intervals (docs/model.md §10).

theta (the chosen design keys) and the scatter s maximise the ordinal probit log-likelihood of
:mod:`leaffab.dropfit.probit`; s is a nuisance, maximised out for every theta. The 95 % interval of
each input is the set where its profile log-likelihood lies within chi2_1(0.95) / 2 = 1.92 of the
maximum (the others and s maximised out). An input is ``identifiable`` when its profile falls by more
than 1.92 somewhere in its plausible range, i.e. when the drops exclude part of the range at 95 %; a
flat profile means they cannot tell its values apart.

The window ends are interpolated over theta (:mod:`leaffab.dropfit.table`); with one input the node
intervals that hold the 95 % set or the maximum are halved until the interpolated ends agree with
the newly simulated ones to within max(1 mm, s / 10) (at most 10 more nodes), and the largest
difference of the last round is reported.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from leaffab.dropfit.adapter import Ball, design_ball
from leaffab.dropfit.likelihood import DropData, Likelihood
from leaffab.dropfit.params import Param
from leaffab.dropfit.probit import probabilities
from leaffab.dropfit.table import EndsTable, grid_points_per_axis, initial_axis, refine_axis, tabulate

CHI2_1_95 = 3.841458820694124
"""chi2 quantile 0.95 with one degree of freedom (scipy.stats.chi2.ppf(0.95, 1))."""
DENSE = 801
"""Values of a single input on which its profile is evaluated before the maximum and the interval
ends are located by root finding."""
DENSE_GRID = {2: 101, 3: 31}
"""Values per input of the tensor grid on which the profile of several inputs is evaluated; their
intervals' ends are interpolated linearly between its values (to 1 % and 3 % of the range)."""
REFINE_ROUNDS = 5
REFINE_PER_ROUND = 3
REFINE_MAX_NODES = 10
"""At most this many nodes added by refinement (each is one simulated window per ball)."""
AT_BOUND = 0.005
"""A fitted value within 0.5 % of its range from a bound is 'at the bound'."""
OUTLIER_P = 1e-3
"""A drop whose outcome has a probability below this under the fit to the other drops is named in a
warning."""


@dataclass(frozen=True)
class ParamFit:
    param: Param
    value: float
    default: float
    interval: tuple[float, float]
    pieces: tuple[tuple[float, float], ...]
    identifiable: bool
    profile: tuple[tuple[float, float], ...] = field(repr=False)
    """(value, profile log-likelihood) pairs over the plausible range."""


@dataclass(frozen=True, eq=False)
class FitResult:
    params: tuple[ParamFit, ...]
    scatter_mm: float
    scatter_interval_mm: tuple[float, float]
    log_likelihood: float
    data: DropData
    table: EndsTable
    interpolation_check_mm: float | None
    warnings: tuple[str, ...]

    @property
    def theta(self) -> np.ndarray:
        return np.array([p.value for p in self.params])

    @property
    def values(self) -> dict[str, float]:
        return {p.param.name: p.value for p in self.params}


# --------------------------------------------------------------------------------------------------
# Maximisation and profiles on a given table


def _unit(params, theta):
    lo = np.array([p.lo for p in params])
    return (np.asarray(theta, float) - lo) / np.array([p.width for p in params])


def _from_unit(params, u):
    lo = np.array([p.lo for p in params])
    return lo + np.clip(np.asarray(u, float), 0.0, 1.0) * np.array([p.width for p in params])


def _maximise(lik: Likelihood, params, starts, fixed: dict[int, float] | None = None):
    """(log L, theta) maximised over the inputs not in ``fixed`` from each start (L-BFGS-B on the
    unit box), the best kept."""
    from scipy.optimize import minimize

    fixed = fixed or {}
    free = [j for j in range(len(params)) if j not in fixed]

    def full(u_free):
        u = np.empty(len(params))
        for j, v in fixed.items():
            u[j] = (v - params[j].lo) / params[j].width
        u[free] = u_free
        return _from_unit(params, u)

    if not free:
        th = full([])
        return float(lik.profile(th[None, :])[0][0]), th

    def neg(u_free):
        v = lik.profile(full(u_free)[None, :])[0][0]
        return 1e300 if not np.isfinite(v) else -float(v)

    best = (-math.inf, None)
    for st in starts:
        u0 = _unit(params, st)[free]
        res = minimize(neg, np.clip(u0, 0, 1), method="L-BFGS-B", bounds=[(0.0, 1.0)] * len(free),
                       options={"eps": 1e-7, "maxiter": 200})
        val = -float(res.fun)
        if val > best[0]:
            best = (val, full(res.x))
    if best[1] is None:
        best = (-math.inf, full(_unit(params, starts[0])[free]))
    return best


def _profile_fn(lik, params, theta_hat, profiles=None):
    """(j, v) -> profile log-likelihood of input j at value v: exact for one input (s maximised
    out), linear between the dense-grid profile's values for several."""
    k = len(params)

    def fn(j, v):
        if k == 1:
            return float(lik.profile(np.array([[v]]))[0][0])
        grid, prof = profiles[j]
        return float(np.interp(v, grid, np.where(np.isfinite(prof), prof, -1e300)))

    return fn


def _crossing(fn, inside, outside, level):
    """The value between ``inside`` (fn >= level) and ``outside`` (fn < level) where fn = level."""
    from scipy.optimize import brentq

    g = lambda x: fn(x) - level  # noqa: E731
    gi, go = g(inside), g(outside)
    if not (np.isfinite(go)) or go >= 0 or gi < 0:
        return outside if gi >= 0 and go >= 0 else inside
    return brentq(g, min(inside, outside), max(inside, outside), xtol=1e-9 * (1 + abs(inside)))


def _pieces(values, prof, level, fn, lo, hi):
    """Runs of ``values`` whose profile is >= level, their ends located by root finding."""
    ok = prof >= level
    out = []
    i = 0
    n = len(values)
    while i < n:
        if not ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and ok[j + 1]:
            j += 1
        a = lo if i == 0 else _crossing(fn, values[i], values[i - 1], level)
        b = hi if j == n - 1 else _crossing(fn, values[j], values[j + 1], level)
        out.append((float(a), float(b)))
        i = j + 1
    return out


def _fit_on_table(table, data, params, defaults, *, dense: int = DENSE):
    """MLE, profiles and intervals of every input on one table (no new simulations)."""
    lik = Likelihood(table, data)
    k = len(params)
    level_drop = CHI2_1_95 / 2.0
    if k == 1:
        p = params[0]
        grid = np.linspace(p.lo, p.hi, dense)
        prof, _ = lik.profile(grid[:, None])
        if not np.any(np.isfinite(prof)):
            return None
        i = int(np.nanargmax(np.where(np.isfinite(prof), prof, -np.inf)))
        from scipy.optimize import minimize_scalar

        a, b = grid[max(i - 1, 0)], grid[min(i + 1, dense - 1)]
        fn1 = lambda x: -float(lik.profile(np.array([[x]]))[0][0])  # noqa: E731
        res = minimize_scalar(fn1, bounds=(a, b), method="bounded", options={"xatol": 1e-9 * p.width})
        th, ll = (res.x, -res.fun) if -res.fun >= prof[i] else (grid[i], prof[i])
        theta_hat = np.array([th])
        ll_hat = float(ll)
        profiles = [(grid, prof)]
    else:
        # several inputs: the profile on a dense tensor grid, maximised over the other axes for each
        # input's profile; the maximum itself refined by L-BFGS-B from the best grid point
        n = DENSE_GRID[k]
        axes = [np.linspace(p.lo, p.hi, n) for p in params]
        pts = np.array(list(itertools.product(*axes)))
        prof_all, _ = lik.profile(pts)
        prof_all = np.where(np.isfinite(prof_all), prof_all, -np.inf)
        if not np.any(np.isfinite(prof_all)):
            return None
        cube = prof_all.reshape((n,) * k)
        best = int(np.argmax(prof_all))
        ll_hat, theta_hat = _maximise(lik, params, [pts[best]])
        if ll_hat < prof_all[best]:
            ll_hat, theta_hat = float(prof_all[best]), pts[best]
        profiles = []
        for j in range(k):
            others = tuple(a for a in range(k) if a != j)
            pr = cube.max(axis=others)
            grid = axes[j]
            # the refined maximum is a point of input j's profile too
            at = int(np.searchsorted(grid, theta_hat[j]))
            profiles.append((np.insert(grid, at, theta_hat[j]), np.insert(pr, at, ll_hat)))
    s_hat = float(lik.profile(theta_hat[None, :])[1][0])
    fn = _profile_fn(lik, params, theta_hat, profiles)
    fits = []
    for j, p in enumerate(params):
        grid, prof = profiles[j]
        level = ll_hat - level_drop
        pieces = _pieces(grid, np.where(np.isfinite(prof), prof, -np.inf), level, lambda v, j=j: fn(j, v), p.lo, p.hi)
        if not pieces:
            pieces = [(float(theta_hat[j]), float(theta_hat[j]))]
        identifiable = bool(np.nanmin(np.where(np.isfinite(prof), prof, -np.inf)) < level)
        interval = (min(a for a, _ in pieces), max(b for _, b in pieces))
        fits.append(ParamFit(p, float(theta_hat[j]), float(defaults[p.name]), interval, tuple(pieces), identifiable,
                             tuple(zip(grid.tolist(), prof.tolist()))))
    return lik, theta_hat, ll_hat, s_hat, fits


def _scatter_interval(lik, params, theta_hat, ll_hat) -> tuple[float, float]:
    """95 % profile-likelihood interval of s (theta maximised out; on a log grid of 41 values)."""
    s_grid = np.exp(np.linspace(math.log(lik.s_min_mm), math.log(lik.s_max_mm), 41))
    if len(params) == 1:
        p = params[0]
        th = np.linspace(p.lo, p.hi, 201)[:, None]
        prof = np.array([np.max(lik.at(np.vstack([th, theta_hat[None, :]]), s)) for s in s_grid])
    else:
        n = DENSE_GRID[len(params)]
        pts = np.array(list(itertools.product(*[np.linspace(p.lo, p.hi, n) for p in params])))
        pts = np.vstack([pts, theta_hat[None, :]])
        prof = np.array([np.max(lik.at(pts, s)) for s in s_grid])
    ok = prof >= ll_hat - CHI2_1_95 / 2.0
    if not ok.any():
        s_hat = float(lik.profile(theta_hat[None, :])[1][0])
        return s_hat, s_hat
    idx = np.flatnonzero(ok)
    lo = s_grid[idx[0]] if idx[0] == 0 else _interp_cross(s_grid, prof, idx[0] - 1, idx[0], ll_hat)
    hi = s_grid[idx[-1]] if idx[-1] == len(s_grid) - 1 else _interp_cross(s_grid, prof, idx[-1] + 1, idx[-1], ll_hat)
    return float(lo), float(hi)


def _interp_cross(x, y, i_out, i_in, ll_hat):
    level = ll_hat - CHI2_1_95 / 2.0
    if not np.isfinite(y[i_out]):
        return x[i_in]
    f = (level - y[i_out]) / (y[i_in] - y[i_out])
    return float(np.exp(np.log(x[i_out]) + f * (np.log(x[i_in]) - np.log(x[i_out]))))


# --------------------------------------------------------------------------------------------------
# The fit with its tabulation


def _ends_error_mm(pred, actual) -> float:
    """Largest difference of two (t, e) arrays in mm; an end found on one side only counts as the
    distance from the other to the escape search limit's side (inf when both cannot be compared)."""
    err = 0.0
    for p, a in zip(pred, actual):
        both = np.isfinite(p) & np.isfinite(a)
        if np.any(both):
            err = max(err, float(np.max(np.abs(p[both] - a[both]))))
        if np.any(np.isfinite(p) != np.isfinite(a)):
            err = math.inf
    return err


def fit(source, data: DropData, params: tuple[Param, ...], defaults: dict[str, float], *, anchors=None,
        extra_balls: tuple[Ball, ...] = (), progress=lambda msg: None) -> FitResult:
    """Fit ``params`` to ``data``; ``source`` is the :class:`~leaffab.dropfit.table.WindowSource`
    of the run, ``anchors`` values per input already simulated (to include as nodes)."""
    from leaffab.errors import LeaffabError

    anchors = anchors or {}
    balls = tuple(dict.fromkeys(data.balls + tuple(extra_balls)))
    names = tuple(p.name for p in params)
    pts = grid_points_per_axis(len(params))
    axes = [initial_axis(p.lo, p.hi, points=pts, anchors=[defaults[p.name], *anchors.get(p.name, ())])
            if len(params) == 1 else np.linspace(p.lo, p.hi, pts) for p in params]
    progress(f"simulating the window on {int(np.prod([len(a) for a in axes])) * len(balls)} values")
    table = tabulate(source, names, axes, balls)
    check = None
    res = _fit_on_table(table, data, params, defaults)
    if res is None:
        raise LeaffabError(_impossible(table, data, params))
    if len(params) == 1:
        p = params[0]
        added = 0
        for _ in range(REFINE_ROUNDS):
            lik, theta_hat, ll_hat, s_hat, fits = res
            grid = np.array([v for v, _ in fits[0].profile])
            prof = np.array([lp for _, lp in fits[0].profile])
            wanted = np.concatenate([grid[prof >= ll_hat - CHI2_1_95 / 2.0 - 1.0], theta_hat])
            if not fits[0].identifiable:
                break  # a flat profile: the ends do not decide anything, so their accuracy does not matter
            # midpoints of node intervals only (never theta_hat itself): the nodes stay on one dyadic
            # grid over the range, so fits of other drops of the same model reuse them
            new = refine_axis(table.axes[0], wanted, min_width=p.width / 256, limit=REFINE_PER_ROUND)
            new = new[: max(0, REFINE_MAX_NODES - added)]
            if not new:
                break
            progress(f"refining the window table near the fit ({len(new)} more values)")
            pred = table.ends_mm(np.array(new)[:, None])
            table = tabulate(source, names, [np.concatenate([table.axes[0], new])], balls)
            added += len(new)
            actual = table.ends_mm(np.array(new)[:, None])  # the new nodes themselves: simulated values
            check = _ends_error_mm(pred, actual)
            res = _fit_on_table(table, data, params, defaults)
            if res is None:
                raise LeaffabError(_impossible(table, data, params))
            if check <= max(1.0, 0.1 * res[3]):
                break
    lik, theta_hat, ll_hat, s_hat, fits = res
    s_int = _scatter_interval(lik, params, theta_hat, ll_hat)
    warnings = _warnings(fits, s_hat, s_int, lik, theta_hat, data, check)
    return FitResult(tuple(fits), s_hat, s_int, ll_hat, data, table, check, tuple(warnings))


def _impossible(table, data, params) -> str:
    names = ", ".join(f"{p.name} in [{p.lo:g}, {p.hi:g}]" for p in params)
    t, e = table.ends_mm(np.array(table.nodes()))
    if np.any(data.codes == 2) and not np.any(np.isfinite(e)):
        rows = ", ".join(str(data.lines[i]) for i in np.flatnonzero(data.codes == 2)[:5])
        return (f"drops on line(s) {rows} escaped (trigger_no_hold), but the model finds no escape below its "
                f"search limit ({table.limit_mm():.0f} mm) for any {names}: fit an input that moves h_escape, or "
                "check those outcomes")
    if np.any(data.codes > 0) and not np.any(np.isfinite(t)):
        return f"drops triggered, but the model finds no trigger for any {names}"
    return f"no value of {names} makes every outcome of the drops possible"


CONTRADICTION_SCATTERS = 3.0
"""Two drops out of order by more than this many fitted scatters contradict the model (it puts the
chance of such a pair near one end below 2 %); closer pairs are what the scatter is."""


def out_of_order(data: DropData) -> list[tuple[float, int, int]]:
    """Pairs (gap mm, lower drop, higher drop) of one ball whose outcomes are out of order with the
    height: the lower drop has the higher outcome (a grasp below a no_trigger, an escape below a grasp
    or a no_trigger), largest gap first."""
    found = []
    for b in range(len(data.balls)):
        idx = np.flatnonzero(data.ball_index == b)
        for i in idx:
            for j in idx:
                if data.h_mm[i] < data.h_mm[j] and data.codes[i] > data.codes[j]:
                    found.append((float(data.h_mm[j] - data.h_mm[i]), int(i), int(j)))
    return sorted(found, key=lambda f: (-f[0], f[1], f[2]))


def _contradictions(data: DropData, s_hat: float, t_mm, e_mm) -> list[str]:
    """The drops that contradict the model. The pair most out of order with the height (a grasp below
    a no_trigger, an escape below a grasp or a no_trigger, same ball) contradicts it when its gap is
    more than 3 times the scatter of the other drops and twice that of all (a wild pair inflates the
    scatter fitted to all drops and would hide behind it; the second condition keeps a pair that is
    simply the widest of many ordinary ones from being called wild). A drop contradicts it when its
    outcome has probability < 1e-3 under the scatter of the other drops. The others' scatter is
    refitted at the fitted ends; when they are perfectly separated, the fitted scatter stands in."""
    from leaffab.dropfit.likelihood import SCATTER_MAX_MM, SCATTER_MIN_MM, max_over_scatter

    def scatter_without(drop_out) -> float:
        rest = np.flatnonzero(~np.isin(np.arange(data.n), drop_out))
        if len(rest) < 3:
            return s_hat
        s_r = float(max_over_scatter(data.codes[rest], data.h_mm[rest], t_mm[None, rest], e_mm[None, rest],
                                     SCATTER_MIN_MM, SCATTER_MAX_MM)[1][0])
        return s_hat if s_r <= SCATTER_MIN_MM * 1.001 else s_r  # the others show no scatter: use the fitted

    out = []
    pairs = out_of_order(data)
    if pairs:
        gap, i, j = pairs[0]
        s_ref = scatter_without([i, j])
        wild = gap > CONTRADICTION_SCATTERS * s_ref and gap > 2.0 * s_hat
        verdict = ("they contradict the model" if wild else
                   f"within what the scatter explains (a contradiction is more than {CONTRADICTION_SCATTERS:g} times "
                   "the others' scatter and 2 times that of all)")
        more = f" ({len(pairs)} such pairs in all)" if len(pairs) > 1 else ""
        out.append(f"drops out of order with the height{more}: line {data.lines[i]}: {data.outcomes[i]} at "
                   f"{data.h_mm[i]:g} mm lies {gap:g} mm below line {data.lines[j]}: {data.outcomes[j]} at "
                   f"{data.h_mm[j]:g} mm with the same ball, {gap / s_ref:.1f} times the scatter of the other drops "
                   f"({s_ref:.0f} mm; {gap / s_hat:.1f} times that of all): {verdict}")
    P = probabilities(data.h_mm, t_mm, e_mm, s_hat)
    p_all = P[np.arange(data.n), data.codes]
    named = 0
    for i in np.argsort(p_all, kind="stable"):
        if p_all[i] >= 0.05 or named >= 3 or data.n < 4:
            break
        s_i = scatter_without([i])
        p_i = float(probabilities(data.h_mm[i], t_mm[i], e_mm[i], s_i)[data.codes[i]])
        if p_i < OUTLIER_P:
            named += 1
            out.append(f"line {data.lines[i]}: {data.outcomes[i]} at {data.h_mm[i]:g} mm has probability {p_i:.1e} "
                       f"under the fit to the other drops (scatter {s_i:.0f} mm): it contradicts the model")
    return out


def jumps(table: EndsTable, ball_index: int, s_mm: float) -> list[tuple[str, float, float, float, float]]:
    """Cells of a one-input table where an end jumps: it changes by more than 3 s and its slope is
    more than 5 times the median slope of that end. (end, value a, value b, end at a, end at b; mm)."""
    if len(table.axes) != 1 or len(table.axes[0]) < 3:
        return []
    x = table.axes[0]
    t, e = table.ends_mm(x[:, None])
    out = []
    for name, h in (("h_trigger", t[ball_index]), ("h_escape", e[ball_index])):
        with np.errstate(invalid="ignore"):
            d = np.diff(h)
        w = np.diff(x)
        ok = np.isfinite(d)
        if ok.sum() < 2:
            continue
        slope = np.abs(d[ok] / w[ok])
        med = float(np.median(slope))
        for i in np.flatnonzero(ok):
            if abs(d[i]) > 3 * s_mm and abs(d[i] / w[i]) > 5 * max(med, 1e-12):
                out.append((name, float(x[i]), float(x[i + 1]), float(h[i]), float(h[i + 1])))
    return out


def _warnings(fits, s_hat, s_int, lik, theta_hat, data, check) -> list[str]:
    from leaffab.dropfit.likelihood import SCATTER_MAX_MM, SCATTER_MIN_MM

    out = []
    for f in fits:
        p = f.param
        if f.value <= p.lo + AT_BOUND * p.width or f.value >= p.hi - AT_BOUND * p.width:
            side = "lower" if f.value <= p.lo + AT_BOUND * p.width else "upper"
            out.append(f"{p.name} = {f.value:.4g} is at the {side} end of its plausible range [{p.lo:g}, {p.hi:g}]: "
                       "the drops ask for a value the range leaves out (the model may lack something they show)")
        if not f.identifiable:
            out.append(f"{p.name} is not identifiable from these drops: its profile likelihood is flat over the "
                       f"whole range [{p.lo:g}, {p.hi:g}] (it never falls 1.92 below its maximum); the interval is "
                       "the whole range")
        elif f.interval[0] <= p.lo or f.interval[1] >= p.hi:
            out.append(f"{p.name}: the 95 % interval reaches the end of the plausible range, which cuts it off")
        if len(f.pieces) > 1:
            out.append(f"{p.name}: the 95 % set is in {len(f.pieces)} pieces ("
                       + ", ".join(f"{a:.4g} to {b:.4g}" for a, b in f.pieces) + "); the interval spans them all")
    if s_hat <= SCATTER_MIN_MM * 1.001:
        out.append(f"the fitted scatter is at its floor ({SCATTER_MIN_MM:g} mm): the outcomes are perfectly "
                   "separated by height, so the interval may be too narrow; drops near the ends will show the scatter")
    if s_hat >= SCATTER_MAX_MM * 0.999:
        out.append(f"the fitted scatter is at its ceiling ({SCATTER_MAX_MM:g} mm): the drops say almost nothing "
                   "about where the ends are")
    t, e = lik.ends(theta_hat[None, :])
    out += _contradictions(data, s_hat, t[0], e[0])
    if len(fits) == 1:
        lo, hi = fits[0].interval
        found = {j for bi in range(len(lik.table.balls)) for j in jumps(lik.table, bi, s_hat)}
        for end, a, b, ha, hb in sorted(found):
            if b >= lo and a <= hi:
                out.append(f"{end} jumps from {ha:.0f} to {hb:.0f} mm between {fits[0].param.name} = {a:.4g} and "
                           f"{b:.4g}, inside the 95 % interval: the model's {end} changes branch there (the outcome "
                           "is not monotonic in the height), so the fit is only as good as the table's nodes there")
    if check is not None and check > max(1.0, 0.1 * s_hat):
        out.append(f"the interpolated window ends differ from newly simulated ones by up to "
                   + ("an end found on one side only" if not math.isfinite(check) else f"{check:.1f} mm")
                   + " after refinement: the ends change abruptly with the input there")
    return out
