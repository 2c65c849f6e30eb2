"""The capture window [h_trigger, h_escape] and its band (docs/model.md §9).

``h_trigger``: the lowest height whose drop leaves the leaf closed (bisection on runs that stop as
soon as that is decided). ``h_escape``: the lowest height above h_trigger whose drop triggers but
does not hold the ball, found on a height sweep up to :data:`ESCAPE_LIMIT_FACTOR` h_trigger and
refined by bisection between the last held and the first escaping height; None when no swept
height escapes (the search limit is reported with it).

The band: every uncertain input (the calibration's stiffness and rest angle at +-1.96 standard
errors, each drop-model input at the ends of its stated range, :mod:`leaffab.dynamics.defaults`)
is set to each end in turn, one at a time, and both window ends are found again; the band is the
base value less / plus the root-sum-square of the shifts below / above it. It covers the stated
input ranges read as independent ~95 % bounds, to first order; not the model's own form (rigid
panels, the uniform mode, a centred ball).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from leaffab.dynamics.simulate import MAX_HEIGHT_M, simulate_drop

ESCAPE_LIMIT_FACTOR = 3.0
"""h_escape is searched up to 3 h_trigger (and at most MAX_HEIGHT_M)."""
SWEEP_POINTS = 8
TOL_M = 5e-4
"""Bisection tolerance of both ends (m); 0.5 mm is about 0.1 % of the prototype's heights."""
SIM = {"sample_dt": None, "rtol": 1e-7}
"""Integration settings of the window search (no time series; tests check the step convergence)."""


@dataclass(frozen=True)
class Window:
    h_trigger_m: float | None
    h_escape_m: float | None
    escape_limit_m: float
    sweep: tuple[tuple[float, str], ...]

    def sweep_json(self) -> list[dict]:
        return [{"height_m": h, "outcome": o} for h, o in self.sweep]


def _outcome(model, h, **sim):
    return simulate_drop(model, h, **{**SIM, **sim}).outcome


def _triggers(model, h, **sim):
    return simulate_drop(model, h, stop_at="trigger", **{**SIM, **sim}).outcome == "triggered"


def _apex(model) -> float:
    return model.rest_z_O_m + model.tables.open.top(model.open_psi_rad) + 2e-4


def trigger_height(model, *, lo: float | None = None, hi: float | None = None, tol_m: float = TOL_M,
                   **sim) -> float | None:
    """Lowest height in [lo, hi] whose drop leaves the leaf closed, by bisection (hi is doubled up
    to MAX_HEIGHT_M until a drop triggers); None when none does."""
    apex = _apex(model)
    if apex >= MAX_HEIGHT_M:
        return None  # the ball cannot even reach the open leaf from the highest drop the model makes
    lo = max(apex, lo if lo is not None else apex)
    hi = min(hi if hi is not None else max(2 * lo, 0.3), MAX_HEIGHT_M)
    while not _triggers(model, hi, **sim):
        if hi >= MAX_HEIGHT_M:
            return None
        lo, hi = hi, min(2 * hi, MAX_HEIGHT_M)
    if _triggers(model, lo, **sim):
        return lo
    return _bracketed(lambda h: _triggers(model, h, **sim), lo, hi, tol_m)


def _bracketed(pred, lo, hi, tol_m):
    """Lowest h in [lo, hi] with pred(h), assuming pred(lo) is False and pred(hi) True."""
    while hi - lo > tol_m:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if pred(mid) else (mid, hi)
    return hi


def capture_window(model, *, points: int = SWEEP_POINTS, tol_m: float = TOL_M, **sim) -> Window:
    """Both ends of the window and the outcome over a height sweep."""
    h_t = trigger_height(model, tol_m=tol_m, **sim)
    if h_t is None:
        return Window(None, None, MAX_HEIGHT_M, ())
    limit = min(ESCAPE_LIMIT_FACTOR * h_t, MAX_HEIGHT_M)
    low = max(0.9 * h_t, _apex(model))
    sweep = [(low, _outcome(model, low, **sim))]
    heights = [h_t * (1 + 1e-3) * (limit / (h_t * (1 + 1e-3))) ** (i / (points - 1)) for i in range(points)]
    h_e = None
    prev = None
    for h in heights:
        o = _outcome(model, h, **sim)
        sweep.append((h, o))
        if h_e is None and o == "trigger_no_hold":
            h_e = h if prev is None else _bracketed(lambda x: _outcome(model, x, **sim) == "trigger_no_hold",
                                                   prev, h, tol_m)
        if o == "grasp":
            prev = h
    return Window(h_t, h_e, limit, tuple(sweep))


def _local_trigger(model, base: float, tol_m: float, **sim):
    pred = lambda h: _triggers(model, h, **sim)  # noqa: E731
    for w in (0.05, 0.25):
        lo, hi = base * (1 - w), base * (1 + w)
        if lo > _apex(model) and not pred(lo) and pred(hi):
            return _bracketed(pred, lo, hi, tol_m)
    return trigger_height(model, tol_m=tol_m, **sim)


def local_window(model, base: Window, *, tol_m: float = TOL_M, **sim) -> tuple[float | None, float | None]:
    """Both ends for a perturbed model, searched near the base window; a sweep of four heights up to
    the base's search limit looks for an escape where the base has none."""
    if base.h_trigger_m is None:
        w = capture_window(model, points=4, tol_m=tol_m, **sim)
        return w.h_trigger_m, w.h_escape_m
    h_t = _local_trigger(model, base.h_trigger_m, tol_m, **sim)
    if h_t is None:
        return None, None
    esc = lambda h: h > h_t and _outcome(model, h, **sim) == "trigger_no_hold"  # noqa: E731
    if base.h_escape_m is not None:
        for w in (0.05, 0.25):
            lo, hi = max(h_t, base.h_escape_m * (1 - w)), base.h_escape_m * (1 + w)
            if not esc(lo) and esc(hi):
                return h_t, _bracketed(esc, lo, hi, tol_m)
    limit = min(ESCAPE_LIMIT_FACTOR * h_t, MAX_HEIGHT_M)
    prev = h_t
    for i in range(1, 5):
        h = h_t * (limit / h_t) ** (i / 4)
        if esc(h):
            return h_t, _bracketed(esc, prev, h, tol_m)
        prev = h
    return h_t, None


SPREAD_ATTR = {"kappa_per_width": "kappa_per_width_sd", "rest_angle_deg": "rest_angle_sd_deg"}
"""Fields of a pooled calibration's ``spread`` (the between-specimen standard deviations of
replicate coupons), when the calibration has one."""


ERR_ATTR = {"kappa_per_width": "kappa_per_width_stderr", "rest_angle_deg": "rest_angle_stderr_deg"}


def calibration_error(calibration, attr: str) -> float:
    """The standard error the band gives a calibration value (``attr`` of :data:`SPREAD_ATTR`): the
    fit's, and a pooled calibration's between-specimen spread (a standard deviation) in quadrature
    when it carries one."""
    pooled = getattr(calibration, "spread", None)
    sd = float(getattr(pooled, SPREAD_ATTR[attr], 0.0) or 0.0) if pooled is not None else 0.0
    return math.hypot(getattr(calibration, ERR_ATTR[attr]), sd)


@dataclass(frozen=True)
class Sensitivity:
    input: str
    change: str
    h_trigger_m: float | None
    h_escape_m: float | None

    def to_json_dict(self) -> dict:
        return {"input": self.input, "change": self.change, "h_trigger_m": self.h_trigger_m,
                "h_escape_m": self.h_escape_m}


def band_cases(base_model, calibration=None, *, loss_range=None, design=None,
               ranges: dict | None = None) -> list[tuple[str, str, dict]]:
    """(input, change, drop_model keyword arguments) for each end of each uncertain input;
    ``ranges`` (keyword -> (lo, hi)) replaces an input's plausible range (a fitted interval)."""
    from dataclasses import replace

    from leaffab.dynamics import defaults as D

    cases = []
    if calibration is not None:
        from leaffab.prediction.threshold import Z95

        for name, attr, unit in (("kappa_per_width", "kappa_per_width", "N*mm/rad/mm"),
                                 ("rest_angle", "rest_angle_deg", "deg")):
            v, err = getattr(calibration, attr), calibration_error(calibration, attr)
            if err > 0:
                for sign in (-1, 1):
                    x = v + sign * Z95 * err
                    cases.append((name, f"{'-' if sign < 0 else '+'}1.96 sigma ({x:.4g} {unit})",
                                  {"calibration": replace(calibration, **{attr: x})}))
    lo, hi = loss_range if loss_range is not None else (D.LOSS_FACTOR_GUESS.low, D.LOSS_FACTOR_GUESS.high)
    for x in (lo, hi):
        if x != base_model.loss_factor:
            cases.append(("loss_factor", f"{base_model.loss_factor:.3g} -> {x:.3g}", {"loss_factor": x}))
    for inp, kw, base in ((D.BALL_MODULUS, "modulus_MPa", base_model.modulus_MPa),
                          (D.BALL_RESTITUTION, "restitution", base_model.restitution),
                          (D.PLATE_FRICTION, "friction", base_model.friction),
                          (D.PLATE_RESTITUTION, "plate_restitution", base_model.plate_restitution)):
        for x in (ranges or {}).get(kw, (inp.low, inp.high)):
            if x != base:
                cases.append((kw, f"{base:g} -> {x:g}", {kw: x}))
    for inp, kind in ((D.PAPER_DENSITY, "paper"), (D.ADHESIVE_DENSITY, "adhesive")):
        if design is not None and not any(_kind(layer) == kind for layer in design.layers):
            continue
        for x in (inp.low, inp.high):
            cases.append((f"{kind}_density", f"{inp.value:g} -> {x:g} kg/m^3",
                          {"kind_scale": {kind: x / inp.value}}))
    return cases


def _kind(layer):
    from leaffab.dynamics.materials import layer_kind

    return layer_kind(layer)


def sensitivity(build, base_model, base: Window, calibration=None, *, loss_range=None, design=None,
                progress=lambda msg: None, ranges: dict | None = None) -> list[Sensitivity]:
    """Both window ends at each end of each uncertain input (:func:`band_cases`). ``build(**kw)``
    rebuilds the model (kwargs of :func:`leaffab.dynamics.model.drop_model`)."""
    out = []
    for name, change, kw in band_cases(base_model, calibration, loss_range=loss_range, design=design, ranges=ranges):
        progress(f"window band: {name} {change}")
        ht, he = local_window(build(**kw), base)
        out.append(Sensitivity(name, change, ht, he))
    return out


def band(base_value: float | None, values: list) -> list | None:
    """[lo, hi]: the base less / plus the root-sum-square of the one-at-a-time shifts below / above
    it (module docstring). A None value (no escape up to the search limit) counts as no shift
    upward; a None base gives [lowest value found or None, None]."""
    if base_value is None:
        found = [v for v in values if v is not None]
        return [min(found) if found else None, None]
    down = up = 0.0
    for v in values:
        if v is None:
            continue
        d = v - base_value
        if d < 0:
            down += d * d
        else:
            up += d * d
    return [base_value - math.sqrt(down), base_value + math.sqrt(up)]


def paired_band(base_value, rows: list[Sensitivity], key: str) -> list | None:
    """:func:`band` with the worse end of each input (the larger shift each way of its two ends)."""
    by_input: dict[str, list] = {}
    for r in rows:
        by_input.setdefault(r.input, []).append(getattr(r, key))
    if base_value is None:
        return band(None, [v for vals in by_input.values() for v in vals])
    down = up = 0.0
    for vals in by_input.values():
        ds = [v - base_value for v in vals if v is not None]
        down += max([0.0] + [-d for d in ds]) ** 2
        up += max([0.0] + ds) ** 2
    return [base_value - math.sqrt(down), base_value + math.sqrt(up)]


def margin_height(window: Window) -> float | None:
    """The height inside the window farthest (in ratio) from both ends: the geometric mean."""
    if window.h_trigger_m is None:
        return None
    hi = window.h_escape_m if window.h_escape_m is not None else window.escape_limit_m
    return math.sqrt(window.h_trigger_m * hi)
