"""The ordinal probit model of a drop's outcome (docs/model.md §10).

With the window ends ``t`` (h_trigger) and ``e`` (h_escape) and the scatter ``s`` of the effective
drop height, all in mm:

    P(no_trigger | h)      = Phi((t - h) / s)
    P(trigger_no_hold | h) = 1 - Phi((e - h) / s)
    P(grasp | h)           = Phi((e - h) / s) - Phi((t - h) / s)

i.e. the drop behaves as one from ``h + s z`` with z standard normal. ``e = inf`` (no escape below
the model's search limit) gives P(trigger_no_hold) = 0; ``t = inf`` (no trigger) gives
P(no_trigger) = 1. An ``e`` below ``t`` (a closed window) is taken as ``e = t``.

Log-probabilities are computed without forming the small differences: ``log_ndtr`` for the tails and
``log(Phi(b) - Phi(a))`` from the tail on the side where both are small.
"""

from __future__ import annotations

import numpy as np

LN_EPS = -745.0
"""log of the smallest double: a log-probability below it is -inf in exp()."""


def _log_ndtr(x):
    from scipy.special import log_ndtr

    return log_ndtr(x)


def log_phi_diff(b, a):
    """``log(Phi(b) - Phi(a))`` for ``b >= a`` (elementwise; -inf where b == a)."""
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    upper = a > 0
    # Upper tail: Phi(b) - Phi(a) = Phi(-a) - Phi(-b), both small when a > 0.
    hi = np.where(upper, -a, b)
    lo = np.where(upper, -b, a)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lhi = _log_ndtr(hi)
        llo = _log_ndtr(lo)
        d = np.where(np.isneginf(llo), -np.inf, llo - lhi)
        out = lhi + np.log1p(-np.exp(np.minimum(d, 0.0)))
    return np.where(b <= a, -np.inf, out)


def log_probabilities(h_mm, t_mm, e_mm, s_mm) -> np.ndarray:
    """log P of each outcome, stacked on a last axis of length 3 (no_trigger, grasp,
    trigger_no_hold); arguments broadcast against each other."""
    h, t, e, s = np.broadcast_arrays(*(np.asarray(x, float) for x in (h_mm, t_mm, e_mm, s_mm)))
    e = np.maximum(e, t)
    with np.errstate(invalid="ignore"):
        zt = np.where(np.isposinf(t), np.inf, (t - h) / s)
        ze = np.where(np.isposinf(e), np.inf, (e - h) / s)
    lp0 = _log_ndtr(zt)
    lp2 = _log_ndtr(-ze)
    lp1 = log_phi_diff(ze, zt)
    return np.stack([lp0, lp1, lp2], axis=-1)


def probabilities(h_mm, t_mm, e_mm, s_mm) -> np.ndarray:
    """P of each outcome (last axis: no_trigger, grasp, trigger_no_hold)."""
    return np.exp(log_probabilities(h_mm, t_mm, e_mm, s_mm))


def log_likelihood(codes, h_mm, t_mm, e_mm, s_mm) -> np.ndarray:
    """Sum over drops (the last axis of the broadcast arguments) of log P(observed outcome).

    ``codes`` are 0, 1, 2 (no_trigger, grasp, trigger_no_hold), one per drop; ``t_mm``, ``e_mm`` are
    each drop's window ends (its own ball's), ``s_mm`` the scatter (broadcast; e.g. shape (..., 1)).
    Only the observed outcome's probability is computed for each drop."""
    codes = np.asarray(codes, int)
    h, t, e, s = np.broadcast_arrays(*(np.asarray(x, float) for x in (h_mm, t_mm, e_mm, s_mm)))
    total = np.zeros(h.shape[:-1])
    with np.errstate(invalid="ignore"):
        for code in (0, 1, 2):
            idx = np.flatnonzero(codes == code)
            if not idx.size:
                continue
            hh, tt, ss = h[..., idx], t[..., idx], s[..., idx]
            ee = np.maximum(e[..., idx], tt)
            zt = np.where(np.isposinf(tt), np.inf, (tt - hh) / ss)
            if code == 0:
                lp = _log_ndtr(zt)
            else:
                ze = np.where(np.isposinf(ee), np.inf, (ee - hh) / ss)
                lp = _log_ndtr(-ze) if code == 2 else log_phi_diff(ze, zt)
            total = total + lp.sum(axis=-1)
    return total


def end_derivatives(h_mm, t_mm, e_mm, s_mm) -> tuple[np.ndarray, np.ndarray]:
    """(dP/dt, dP/de) of each outcome (last axis as :func:`probabilities`), per mm."""
    from scipy.stats import norm

    h, t, e, s = np.broadcast_arrays(*(np.asarray(x, float) for x in (h_mm, t_mm, e_mm, s_mm)))
    with np.errstate(invalid="ignore"):
        ft = np.where(np.isfinite(t), norm.pdf((t - h) / s) / s, 0.0)
        fe = np.where(np.isfinite(e) & (e > t), norm.pdf((e - h) / s) / s, 0.0)
    zero = np.zeros_like(ft)
    return np.stack([ft, -ft, zero], axis=-1), np.stack([zero, fe, -fe], axis=-1)
