"""Rate-independent crease hysteresis consistent with the fitted loading branch (docs/model.md §7).

The calibration fits k to the loading branch. A crease with elastic stiffness ``k_el = k / (1 + eta)``
that resists its own motion with ``eta k_el |rho - rest|`` needs ``k_el (1 + eta) (rest - rho) = k
(rest - rho)`` to be loaded (moved away from rest) and gives back ``k (1 - eta) / (1 + eta) (rest - rho)``
when unloaded, so a cycle's loss factor ``(W_load - W_unload) / (W_load + W_unload)`` is eta, as
:mod:`leaffab.calibration.loss` defines it.
"""

from __future__ import annotations


def elastic_stiffness(k_loading, eta: float):
    """``k_el = k / (1 + eta)`` (works on numbers and numpy arrays)."""
    return k_loading / (1.0 + eta)


def resisting_moment(k_el, eta: float, deviation):
    """The size of the moment that resists the crease's motion, ``eta k_el |rho - rest|``."""
    return eta * k_el * abs(deviation)


def applied_moment(k_loading: float, eta: float, rest: float, rho: float, moving_away: bool) -> float:
    """The moment the fixture must apply to hold the crease at rho while it moves away from rest
    (loading) or back towards it (unloading): elastic part plus or minus the resistance."""
    k_el = elastic_stiffness(k_loading, eta)
    dev = rest - rho
    r = resisting_moment(k_el, eta, dev)
    return k_el * dev + (r if moving_away else -r) * (1.0 if dev >= 0 else -1.0)
