"""Compliant contact laws of the drop model (docs/model.md §9): Hertz's sphere-on-flat law with
Hunt-Crossley damping, and the exact restitution that law gives.

Hertz (Johnson, *Contact Mechanics*, §4.2): a sphere of radius R pressed a depth delta into a flat
carries ``F_el = (4/3) E* sqrt(R) delta^(3/2)``, ``1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2``, and
stores ``U = (8/15) E* sqrt(R) delta^(5/2)``. Hunt and Crossley (J. Appl. Mech. 42, 1975) multiply
the elastic force by ``(1 + c delta_dot)``, so the force is continuous at first touch and at
separation, and the restitution falls with the impact speed.

Restitution of a free impact on a rigid flat. With ``m x'' = -K x^p (1 + c x')`` and ``v = x'``,
``m v dv / (1 + c v) = -K x^p dx``; over the whole impact x starts and ends at 0, so the right side
integrates to 0 and ``int v / (1 + c v) dv = 0`` from ``v_in`` to ``-v_out``. With ``u = c v``:

    u_in - ln(1 + u_in) = -u_out - ln(1 - u_out),        e = v_out / v_in = u_out / u_in

exactly, for any K, p and mass (it holds because the force depends on x and x' alone). ``u_out`` is
always below 1, so the force never pulls. :func:`damping_for_restitution` inverts it: the ``c``
that gives restitution e at the stated speed.
"""

from __future__ import annotations

import math


def effective_modulus_Pa(E1_Pa: float, nu1: float, E2_Pa: float = math.inf, nu2: float = 0.0) -> float:
    """``E*`` of two elastic bodies (a rigid second body when ``E2_Pa`` is inf)."""
    inv = (1.0 - nu1 * nu1) / E1_Pa + (0.0 if math.isinf(E2_Pa) else (1.0 - nu2 * nu2) / E2_Pa)
    return 1.0 / inv


def hertz_constant(E_star_Pa: float, radius_m: float) -> float:
    """``K`` of ``F = K delta^(3/2)`` for a sphere of radius R on a flat: ``(4/3) E* sqrt(R)``."""
    return 4.0 / 3.0 * E_star_Pa * math.sqrt(radius_m)


def _f(u: float) -> float:
    return u - math.log1p(u)


def restitution(u_in: float) -> float:
    """Restitution of a Hunt-Crossley impact with ``u_in = c v_in`` (the relation above, solved for
    ``u_out`` by bisection on [0, 1), where ``-u - ln(1 - u)`` rises from 0 to infinity)."""
    if u_in <= 0:
        return 1.0
    target = _f(u_in)
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if -mid - math.log1p(-mid) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    return 0.5 * (lo + hi) / u_in


def damping_for_restitution(e: float, speed_m_s: float) -> float:
    """The Hunt-Crossley ``c`` (s/m) for which a free impact at ``speed_m_s`` has restitution ``e``.

    e = 1 is c = 0; e = 0 has no finite c (the restitution only tends to 0 as c grows), so e is
    clipped to 1e-3. Bisection on ln(u_in): the restitution falls monotonically with u_in."""
    if e >= 1.0:
        return 0.0
    e = max(e, 1e-3)
    lo, hi = -30.0, 30.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if restitution(math.exp(mid)) > e:
            lo = mid
        else:
            hi = mid
    return math.exp(0.5 * (lo + hi)) / speed_m_s


def static_sink(weight_N: float, K: float) -> float:
    """Depth at which ``K delta^(3/2)`` carries ``weight_N``."""
    return (weight_N / K) ** (2.0 / 3.0)


def resting_energy_floor(weight_N: float, K: float) -> float:
    """``min over x of (W x + K (-x)_+^(5/2) 2/5)``: the lowest value weight plus Hertz energy can
    take when a body of weight W sinks into a Hertz contact (x its height above the surface). It is
    ``-(3/5) W delta*`` at the resting depth ``delta* = (W/K)^(2/3)``."""
    return -0.6 * weight_N * static_sink(weight_N, K)
