"""One drop: the ball, the leaf and the plate from release until the outcome is decided
(docs/model.md §9; README "Drop dynamics").

Coordinates: the ball's centre height z_b, the leaf's uniform-mode angle psi and the height z_O of
the leaf's centre vertex O above the plate (the leaf may lift off). With the tables of
:mod:`leaffab.dynamics.leaf` the Lagrangian is

    T = 1/2 m zdot_b^2 + 1/2 I psidot^2 + M a psidot zdot_O + 1/2 M zdot_O^2
    V = m g z_b + M g (z_O + z_cm(psi)) + E_el(psi) + U_ball + U_plate

so that, with Q the generalised forces,

    [I    M a] [psiddot ]   [Q_psi - 1/2 I' psidot^2 - s R]
    [M a  M  ] [zddot_O ] = [Q_z   - M a' psidot^2        ],     m zddot_b = Q_b.

Contacts (all compliant, :mod:`leaffab.dynamics.contact`):

- ball on each panel it overlaps, delta = R - d(psi, z_b - z_O) from the distance tables, force
  ``K delta^1.5 (1 + c delta_dot)`` along the normal from the closest point: on the ball ``F dd/ds``,
  on the leaf ``F dd/dpsi`` and ``-F dd/ds`` (the gradient of the contact energy, so it is exactly
  Newton's third law); the ball on the plate likewise;
- each leaf vertex below the plate: ``N = K_p delta^1.5 (1 + c_p delta_dot)`` up on the leaf, and
  Coulomb friction ``mu N`` against its horizontal sliding, a generalised force
  ``mu N |d x_h / d psi|`` against psidot.

R, the rate-independent resistance, is the crease hysteresis ``eta D(psi)`` (each crease resists its
own motion with ``eta k_el |rho - rest|``, docs/model.md §7) plus the tips' friction; s =
sign(psidot). At psidot = 0 the leaf sticks while the holding force it needs,
``|Q_psi - a Q_z|``, is at most R (then psi stays and only z_O and the ball move), and slips the
way that force points once it exceeds R.

The flat state is a kink of the path: the two branches meet there with different velocity fields.
Passing it, the generalised velocity is projected onto the new branch in the kinetic-energy metric
(the perfectly plastic transition of a rigid mechanism), ``M_new qdot_new = B qdot_old`` with
``B = [[I_new,old, M a_new], [M a_old, M]]``; the energy it takes is counted as lost. O then meets
the plate through its contact law (restitution ``plate_restitution``). At the branch ends (panels
meeting each other) psi rebounds with the plate restitution.

Outcomes are decided by energy bounds (the mechanical energy never grows): ``no_trigger`` when the
leaf is open and the energy is below the least a state at psi = 0 needs; with the leaf closed and
the energy below both that and the least a state with the ball's centre at the tips' height
needs, the ball can neither leave nor get in and the leaf cannot reopen: ``grasp`` if the ball is
inside (its centre below the lowest tip), ``trigger_no_hold`` otherwise. A ball that flies clear
above the closed leaf (nothing holds it sideways) while the leaf alone cannot reopen is thrown out:
``trigger_no_hold``. Runs not decided by the time limit are classified as they stand (``note``
says so).

Integration: an embedded Dormand-Prince 5(4) pair in plain float arithmetic (Hairer, Norsett and
Wanner, *Solving ODEs I*, II.5), step control on rtol/atol, events located on the cubic Hermite
interpolant of each step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from leaffab.dynamics.leaf import G
from leaffab.dynamics.model import DECISION_MARGIN_J
from leaffab.errors import LeaffabError

MAX_HEIGHT_M = 10.0
MAX_TIME_S = 10.0
DEFAULT_TIME_S = 3.0
"""Simulated time limit after release (s)."""
MAX_STEPS = 50_000
"""Integration steps (accepted or not) one drop may take."""
MAX_EVENTS = 2000
"""Stick/slip, turn, branch-end and flat-state events one drop may meet."""
MAX_EVALUATIONS = 200_000
"""Evaluations of the forces (the right-hand side and the event functions) one drop may make: the
work bound. A drop of the bundled designs takes 2,000-35,000 (benchmarks/bench_drop.py prints the prototype's); one evaluation
costs 7-14 us (centred, off centre; a shared 2-core machine), so the bound ends a run within about 1.5-3 s of CPU whatever its inputs. A run that hits
any of these three bounds ends with :class:`DropWorkError`, naming the inputs most likely to blame,
rather than an outcome nobody could trust."""
RTOL = 1e-8
ATOL = (1e-10, 1e-8, 1e-10, 1e-8, 1e-11, 1e-8, 1e-10)
"""Absolute tolerances of (z_b, zdot_b, psi, psidot, z_O, zdot_O, dissipated energy)."""
SAMPLE_DT = 5e-4
OUTCOMES = ("no_trigger", "grasp", "trigger_no_hold")
DECIDE_EVERY = 3
"""The energy bounds are checked every third step (and at every event): the energy only falls, so a
later check decides the same, a few steps on."""
START_GAP_M = 1e-4
"""The free fall is solved in closed form down to 0.1 mm above the first contact."""

# Dormand-Prince 5(4) (Hairer, Norsett and Wanner, table II.5.2)
_A21 = 1 / 5
_A31, _A32 = 3 / 40, 9 / 40
_A41, _A42, _A43 = 44 / 45, -56 / 15, 32 / 9
_A51, _A52, _A53, _A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
_A61, _A62, _A63, _A64, _A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
_B1, _B3, _B4, _B5, _B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
_E1, _E3, _E4, _E5, _E6, _E7 = 71 / 57600, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40


class BelowApexError(LeaffabError):
    """A drop that would start with the ball inside the open leaf (the caller names its flag)."""

    def __init__(self, height_m: float, apex_m: float):
        super().__init__(f"a drop from {height_m:g} m starts below the open leaf's apex ({apex_m * 1000:.1f} mm above "
                         "the plate)")
        self.height_m, self.apex_m = height_m, apex_m


class DropWorkError(LeaffabError):
    """One drop needed more work than :data:`MAX_EVALUATIONS` (or steps, or events) allow."""


def _suspects(model) -> str:
    """The inputs a run that does not settle most likely owes it to: those outside the drop model's
    stated ranges (docs/model.md §9), else the ball's."""
    from leaffab.dynamics import defaults as D

    out = [f"{key} {value:g} (stated range {inp.low:g}-{inp.high:g})"
           for key, value, inp in (("[ball] modulus_MPa", model.modulus_MPa, D.BALL_MODULUS),
                                   ("[ball] restitution", model.restitution, D.BALL_RESTITUTION),
                                   ("[dynamics] plate_friction", model.friction, D.PLATE_FRICTION),
                                   ("[dynamics] plate_restitution", model.plate_restitution, D.PLATE_RESTITUTION))
           if not inp.low <= value <= inp.high]
    ratio = model.ball_mass_kg / model.tables.mass_kg
    if not 0.01 <= ratio <= 100:
        out.append(f"[ball] mass_g {model.ball_mass_kg * 1000:g} ({ratio:.3g} times the leaf's "
                   f"{model.tables.mass_kg * 1000:.3g} g)")
    return "; ".join(out) if out else "no input lies outside its stated range: look at [ball] mass_g, radius_mm and " \
        "modulus_MPa first"


@dataclass(frozen=True, eq=False)
class DropResult:
    outcome: str
    height_m: float
    offset_mm: float
    triggered: bool
    t_trigger_s: float | None
    t_decided_s: float | None
    impacts: int
    note: str
    max_overlap_m: dict
    series: dict = field(repr=False)
    work: dict = field(default_factory=dict, repr=False)
    """Integration steps, events and force evaluations the run took (not in the JSON)."""

    def to_json_dict(self) -> dict:
        """The object ``leaffab drop --json`` prints (keys fixed by the README's CLI reference)."""
        return {
            "outcome": self.outcome,
            "height_m": self.height_m,
            "offset_mm": self.offset_mm,
            "triggered": self.triggered,
            "t_trigger_s": self.t_trigger_s,
            "t_decided_s": self.t_decided_s,
            "impacts": self.impacts,
            "note": self.note,
            "max_overlap_mm": {k: v * 1000 for k, v in self.max_overlap_m.items()},
            "series": {k: [float(x) for x in v] for k, v in self.series.items()},
        }


def _system(model, closed: bool, stuck: bool, s: float, work: list):
    """(derivative, forces) of the equations of motion on one branch in one stick/slip mode, as
    closures over plain floats; each evaluation of the forces adds one to ``work[0]``."""
    tab = model.tables
    b = tab.closed if closed else tab.open
    m = model.ball_mass_kg
    M = tab.mass_kg
    R = tab.ball_radius_m
    Kb, cb = model.ball_K, model.ball_c
    Kp, cp = model.plate_K, model.plate_c
    mu = model.friction
    eta = model.loss_factor
    core = b.core  # per psi cell: the cubic coefficients of I, z_cm, E_el and D
    panels = [(pc.dist.grad, pc.reach, pc.count) for pc in b.panels]
    verts = list(zip(b.heights, b.slides, b.low, tab.counts[1:]))
    psi0 = b.psi_lo
    dpsi = (b.psi_hi - b.psi_lo) / (len(b.low[0]))
    ncell = len(b.low[0])
    mg, Mg = m * G, M * G

    def forces(y):
        work[0] += 1
        zb, vb, psi, w, zo, vo = y[0], y[1], y[2], y[3], y[4], y[5]
        ic = int((psi - psi0) / dpsi)
        ic = 0 if ic < 0 else (ncell - 1 if ic >= ncell else ic)
        t = psi - (psi0 + ic * dpsi)
        c0, c1, c2, c3, g0, g1, g2, _, e0, e1, e2, _, d0, d1, d2, d3 = core[ic]
        I = ((c0 * t + c1) * t + c2) * t + c3
        I1 = (3 * c0 * t + 2 * c1) * t + c2
        a = (3 * g0 * t + 2 * g1) * t + g2
        a1 = 6 * g0 * t + 2 * g1
        Fb = -mg
        Qp = -((3 * e0 * t + 2 * e1) * t + e2) - Mg * a
        Fz = -Mg
        P = 0.0
        resist = eta * (((d0 * t + d1) * t + d2) * t + d3) if eta else 0.0
        sb = zb - zo
        rel = vb - vo
        for grad, reach, cnt in panels:
            if sb > reach[ic]:
                continue
            d, dp, ds = grad(psi, sb)
            if d >= R:
                continue
            delta = R - d
            ddot = -(ds * rel + dp * w)
            fel = Kb * delta * math.sqrt(delta)
            f = fel * (1.0 + cb * ddot)
            if f < 0.0:
                f = 0.0
            Fb += cnt * f * ds
            Fz -= cnt * f * ds
            Qp += cnt * f * dp
            P += cnt * (f - fel) * ddot
        if zb < R:
            delta = R - zb
            fel = Kb * delta * math.sqrt(delta)
            f = fel * (1.0 - cb * vb)
            if f < 0.0:
                f = 0.0
            Fb += f
            P -= (f - fel) * vb
        if zo < 0.0:
            delta = -zo
            nel = Kp * delta * math.sqrt(delta)
            n = nel * (1.0 - cp * vo)
            if n < 0.0:
                n = 0.0
            Fz += n
            P -= (n - nel) * vo
        for hgt, slide, low, cnt in verts:
            if zo + low[ic] > 0.0:
                continue
            h, h1, _ = hgt.all(psi)
            x = zo + h
            if x >= 0.0:
                continue
            delta = -x
            ddot = -(vo + h1 * w)
            nel = Kp * delta * math.sqrt(delta)
            n = nel * (1.0 + cp * ddot)
            if n < 0.0:
                n = 0.0
            Fz += cnt * n
            Qp += cnt * n * h1
            P += cnt * (n - nel) * ddot
            if mu:
                resist += mu * cnt * n * slide(psi)
        return Fb, Qp, Fz, P, resist, I, I1, a, a1

    if stuck:
        def deriv(y):
            Fb, Qp, Fz, P, resist, I, I1, a, a1 = forces(y)
            return (y[1], Fb / m, 0.0, 0.0, y[5], Fz / M, P)
    else:
        def deriv(y):
            Fb, Qp, Fz, P, resist, I, I1, a, a1 = forces(y)
            w = y[3]
            qp = Qp - s * resist - 0.5 * I1 * w * w
            qz = Fz - M * a1 * w * w
            pdd = (qp - a * qz) / (I - M * a * a)
            zdd = qz / M - a * pdd
            return (y[1], Fb / m, w, pdd, y[5], zdd, P + resist * abs(w))
    return deriv, forces


def energy(model, closed: bool, y) -> tuple[float, float, float, float, float]:
    """(mechanical energy, ball energy, leaf kinetic, crease, leaf alone) of state y (J)."""
    tab = model.tables
    b = tab.closed if closed else tab.open
    zb, vb, psi, w, zo, vo = y[:6]
    m, M, R = model.ball_mass_kg, tab.mass_kg, tab.ball_radius_m
    Kb, Kp = model.ball_K, model.plate_K
    I = b.inertia(psi)
    a = b.com.d1(psi)
    ek = 0.5 * I * w * w + M * a * w * vo + 0.5 * M * vo * vo
    ec = b.crease(psi)
    up = 0.4 * Kp * (-zo) ** 2.5 if zo < 0 else 0.0
    for h, n in zip(b.heights, tab.counts[1:]):
        x = zo + h(psi)
        if x < 0:
            up += n * 0.4 * Kp * (-x) ** 2.5
    leaf = ek + ec + M * G * (zo + b.com(psi)) + up
    ub = 0.4 * Kb * (R - zb) ** 2.5 if zb < R else 0.0
    for pc in b.panels:
        d = pc.distance(psi, zb - zo)
        if d < R:
            ub += pc.count * 0.4 * Kb * (R - d) ** 2.5
    eb = 0.5 * m * vb * vb + m * G * zb
    return eb + leaf + ub, eb, ek, ec, leaf


def overlaps(model, closed: bool, y) -> dict:
    """Largest overlap of the ball with each panel class and with the plate at state y (m)."""
    b = model.tables.closed if closed else model.tables.open
    R = model.tables.ball_radius_m
    out = {pc.name: max(0.0, R - pc.distance(y[2], y[0] - y[4])) for pc in b.panels}
    out["plate"] = max(0.0, R - y[0])
    return out


def _hermite(h, y0, f0, y1, f1, theta, i):
    """Cubic Hermite interpolant of component i at t0 + theta h."""
    t2 = theta * theta
    t3 = t2 * theta
    return ((2 * t3 - 3 * t2 + 1) * y0[i] + (t3 - 2 * t2 + theta) * h * f0[i] + (-2 * t3 + 3 * t2) * y1[i]
            + (t3 - t2) * h * f1[i])


def _state_at(h, y0, f0, y1, f1, theta):
    return tuple(_hermite(h, y0, f0, y1, f1, theta, i) for i in range(7))


def _root(fun, lo=0.0, hi=1.0, flo=None, iters=50):
    """theta in (lo, hi] where fun changes sign (bisection; fun(lo) and fun(hi) differ in sign)."""
    flo = fun(lo) if flo is None else flo
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        fm = fun(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    return hi


def _project(model, y, to_closed: bool):
    """The velocities after the flat passage (the plastic transition, module docstring) and the
    kinetic energy it takes."""
    tab = model.tables
    M = tab.mass_kg
    new, old = (tab.closed, tab.open) if to_closed else (tab.open, tab.closed)
    w, vo = y[3], y[5]
    I_n = new.inertia(0.0)
    a_n, a_o = new.com_slope_end, old.com_slope_end
    r1 = tab.cross_inertia * w + M * a_n * vo
    r2 = M * a_o * w + M * vo
    det = I_n * M - M * M * a_n * a_n
    w2 = (M * r1 - M * a_n * r2) / det
    v2 = (I_n * r2 - M * a_n * r1) / det
    I_o = old.inertia(0.0)
    before = 0.5 * I_o * w * w + M * a_o * w * vo + 0.5 * M * vo * vo
    after = 0.5 * I_n * w2 * w2 + M * a_n * w2 * v2 + 0.5 * M * v2 * v2
    return w2, v2, before - after


def simulate_drop(model, height_m: float, *, t_max_s: float = DEFAULT_TIME_S, stop_at: str = "outcome",
                  rtol: float = RTOL, max_step: float = 5e-3, sample_dt: float | None = SAMPLE_DT,
                  decide: bool = True) -> DropResult:
    """Drop the ball from ``height_m`` (plate to the ball's bottom) onto the leaf at rest open.

    ``stop_at``: ``"outcome"`` ends the run when the outcome is decided, ``"trigger"`` as soon as it
    is decided whether the leaf ends closed (enough for the trigger height), ``"never"`` runs to
    ``t_max_s``. ``sample_dt`` None records no time series; ``decide`` False turns the energy-bound
    decisions off (for the tests).
    """
    if not (math.isfinite(height_m) and 0 < height_m <= MAX_HEIGHT_M):
        raise ValueError(f"drop height must be in (0, {MAX_HEIGHT_M:g}] m, got {height_m!r}")  # callers check theirs
    if not (0 < t_max_s <= MAX_TIME_S):
        raise ValueError(f"time limit must be in (0, {MAX_TIME_S:g}] s, got {t_max_s!r}")
    if stop_at not in ("outcome", "trigger", "never"):
        raise ValueError(stop_at)
    tab = model.tables
    R = tab.ball_radius_m
    m = model.ball_mass_kg
    psi0, z0 = model.open_psi_rad, model.rest_z_O_m
    apex = z0 + tab.open.top(psi0)
    if height_m < apex + START_GAP_M:
        raise BelowApexError(height_m, apex)
    t_c = math.sqrt(2.0 * (height_m - apex - START_GAP_M) / G)
    samples = []
    closed = False
    E0 = energy(model, False, (height_m + R, 0.0, psi0, 0.0, z0, 0.0, 0.0))[0]

    def record(t, y, cl):
        e, eb, ek, ec, _ = energy(model, cl, y)
        samples.append((t, y[0] - R, y[1], y[2], y[4], e, y[6], eb, ek, ec, y[3], y[5]))

    if sample_dt is not None:
        for i in range(40):
            t = t_c * i / 40
            record(t, (height_m + R - 0.5 * G * t * t, -G * t, psi0, 0.0, z0, 0.0, 0.0), False)
    y = (apex + START_GAP_M + R, -G * t_c, psi0, 0.0, z0, 0.0, 0.0)
    t = t_c
    stuck, s = True, 0.0
    work = [0]
    deriv, forces = _system(model, closed, stuck, s, work)

    def slip_sign(yy):
        Fb, Qp, Fz, P, resist, I, I1, a, a1 = forces(yy)
        drive = Qp - a * Fz
        if abs(drive) <= resist:
            return 0.0
        return 1.0 if drive > 0 else -1.0

    hysteretic = model.loss_factor > 0 or model.friction > 0
    """Without crease hysteresis and friction nothing resists at psidot = 0: no stick, no turns."""
    s = slip_sign(y) if hysteretic else 1.0
    stuck = s == 0.0
    deriv, forces = _system(model, closed, stuck, s, work)
    f = deriv(y)
    h = 1e-5
    atol = ATOL
    triggered, t_trigger, t_decided = False, None, None
    outcome, note = None, ""
    impacts = 0
    in_contact = False
    max_ov: dict = {}
    events = 0
    steps = 0
    last_sample = t
    flat_J = model.flat_bound_J - DECISION_MARGIN_J
    cross_J = model.cross_bound_J - DECISION_MARGIN_J
    flat_leaf_J = model.flat_bound_leaf_J - DECISION_MARGIN_J
    def step(y, f, h):
        """One Dormand-Prince step: (y1, f(y1), the scaled error norm)."""
        k1 = f
        k2 = deriv([a + h * (_A21 * b1) for a, b1 in zip(y, k1)])
        k3 = deriv([a + h * (_A31 * b1 + _A32 * b2) for a, b1, b2 in zip(y, k1, k2)])
        k4 = deriv([a + h * (_A41 * b1 + _A42 * b2 + _A43 * b3) for a, b1, b2, b3 in zip(y, k1, k2, k3)])
        k5 = deriv([a + h * (_A51 * b1 + _A52 * b2 + _A53 * b3 + _A54 * b4)
                    for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)])
        k6 = deriv([a + h * (_A61 * b1 + _A62 * b2 + _A63 * b3 + _A64 * b4 + _A65 * b5)
                    for a, b1, b2, b3, b4, b5 in zip(y, k1, k2, k3, k4, k5)])
        y1 = tuple(a + h * (_B1 * b1 + _B3 * b3 + _B4 * b4 + _B5 * b5 + _B6 * b6)
                   for a, b1, b3, b4, b5, b6 in zip(y, k1, k3, k4, k5, k6))
        f1 = deriv(y1)
        err = 0.0
        for a, a1, b1, b3, b4, b5, b6, b7, tol in zip(y, y1, k1, k3, k4, k5, k6, f1, atol):
            ej = h * (_E1 * b1 + _E3 * b3 + _E4 * b4 + _E5 * b5 + _E6 * b6 + _E7 * b7)
            sc = tol + rtol * (abs(a) if abs(a) > abs(a1) else abs(a1))
            r = abs(ej) / sc
            if not r < 1e100:  # a trial step far too long (or not finite): shrink it
                return y1, f1, math.inf
            err += r * r
        return y1, f1, math.sqrt(err / 7)

    def out_of_work(what: str):
        return DropWorkError(f"{model.design_name}: a drop from {height_m:g} m did not settle within {what} "
                             f"({t:.3g} s simulated; bounds of docs/model.md §9): {_suspects(model)}")

    while t < t_max_s:
        steps += 1
        if steps > MAX_STEPS:
            raise out_of_work(f"{MAX_STEPS} integration steps")
        if work[0] > MAX_EVALUATIONS:
            raise out_of_work(f"{MAX_EVALUATIONS} evaluations of the forces")
        h = min(h, max_step, t_max_s - t)
        y1, f1, err = step(y, f, h)
        if err > 1.0:
            h *= 0.2 if err == math.inf else max(0.2, 0.9 * err ** -0.2)
            continue
        # events in this step: the flat state, the end of the branch, a turn, an unstick
        b = tab.closed if closed else tab.open
        ev = None
        if (not closed and y1[2] > 0.0) or (closed and y1[2] < 0.0):
            ev = ("flat", _root(lambda th: _hermite(h, y, f, y1, f1, th, 2), flo=y[2]))
        if y1[2] < b.psi_lo or y1[2] > b.psi_hi:
            edge = b.psi_lo if y1[2] < b.psi_lo else b.psi_hi
            th = _root(lambda th: _hermite(h, y, f, y1, f1, th, 2) - edge, flo=y[2] - edge)
            if ev is None or th < ev[1]:
                ev = ("end", th)
        if hysteretic and not stuck and y1[3] * s < 0.0:
            th = _root(lambda th: _hermite(h, y, f, y1, f1, th, 3), flo=y[3])
            if ev is None or th < ev[1]:
                ev = ("turn", th)
        if stuck:
            def unstick(th):
                yy = _state_at(h, y, f, y1, f1, th)
                Fb, Qp, Fz, P, resist, I, I1, a, a1 = forces(yy)
                return abs(Qp - a * Fz) - resist

            u1 = unstick(1.0)
            if u1 > 0.0:
                th = _root(unstick, flo=unstick(0.0))
                if ev is None or th < ev[1]:
                    ev = ("unstick", th)
        if ev is not None:
            name, th = ev
            # the state at the event by a full-order step of the located length
            y1 = step(y, f, th * h)[0]
            t1 = t + th * h
            events += 1
            if events > MAX_EVENTS:
                raise out_of_work(f"{MAX_EVENTS} stick/slip and flat-state events")
            if name == "flat":
                w2, v2, lost = _project(model, y1, not closed)
                closed = not closed
                y1 = (y1[0], y1[1], 0.0, w2, y1[4], v2, y1[6] + lost)
                s = 1.0 if w2 > 0 else (-1.0 if w2 < 0 else 0.0)
                if closed and not triggered:
                    triggered, t_trigger = True, t1
            elif name == "end":
                bb = tab.closed if closed else tab.open
                edge = bb.psi_lo if y1[2] < 0.5 * (bb.psi_lo + bb.psi_hi) else bb.psi_hi
                e_end = model.plate_restitution
                w_old = y1[3]
                a = bb.com.d1(edge)
                w_new = -e_end * w_old
                v_new = y1[5] - a * (w_new - w_old)
                ek_old = energy(model, closed, y1)[2]
                y1 = (y1[0], y1[1], edge, w_new, y1[4], v_new, y1[6])
                ek_new = energy(model, closed, y1)[2]
                y1 = y1[:6] + (y1[6] + ek_old - ek_new,)
                s = 1.0 if w_new > 0 else -1.0
            elif name == "turn":
                y1 = (y1[0], y1[1], y1[2], 0.0, y1[4], y1[5], y1[6])
                deriv, forces = _system(model, closed, False, s, work)
                s = slip_sign(y1)
            elif name == "unstick":
                s = slip_sign(y1)
                if s == 0.0:  # at the root itself: push it the way the force points
                    Fb, Qp, Fz, P, resist, I, I1, a, a1 = forces(y1)
                    s = 1.0 if Qp - a * Fz > 0 else -1.0
            stuck = s == 0.0 and y1[3] == 0.0
            if not stuck and s == 0.0:
                s = 1.0 if y1[3] > 0 else -1.0
            deriv, forces = _system(model, closed, stuck, s, work)
            f1 = deriv(y1)
            h = max(h * th, 1e-7)
        else:
            t1 = t + h
            h *= min(5.0, max(0.2, 0.9 * err ** -0.2)) if err > 0 else 5.0
        y, f, t = y1, f1, t1
        # bookkeeping at the step's end
        ov = overlaps(model, closed, y)
        touching = any(v > 0 for k_, v in ov.items() if k_ != "plate")
        if touching and not in_contact:
            impacts += 1
        in_contact = touching
        for k_, v in ov.items():
            if v > max_ov.get(k_, 0.0):
                max_ov[k_] = v
        if sample_dt is not None and (t - last_sample >= sample_dt or ev is not None):
            record(t, y, closed)
            last_sample = t
        if not decide or stop_at == "never":
            continue
        if steps % DECIDE_EVERY and ev is None:
            continue
        E = energy(model, closed, y)
        if E[0] < flat_J:
            if not closed:
                outcome, t_decided = "no_trigger", t
                note = ("the energy left cannot reach the flat state" if not triggered else
                        "the leaf reopened and the energy left cannot reach the flat state again")
                break
            if stop_at == "trigger":
                break
            if E[0] < cross_J:
                inside = y[0] < y[4] + tab.closed.tip(y[2])
                outcome, t_decided = ("grasp" if inside else "trigger_no_hold"), t
                note = ("the energy left can neither reopen the leaf nor move the ball past the tips: "
                        + ("the ball is held inside" if inside else "the ball stays outside the leaf"))
                break
        if closed and not touching and y[1] > 0 and y[0] - R > y[4] + tab.closed.top(y[2]) and E[4] < flat_leaf_J:
            outcome, t_decided = ("triggered" if stop_at == "trigger" else "trigger_no_hold"), t
            note = "the ball flew clear above the closed leaf (thrown out)"
            break
    if sample_dt is not None and (not samples or samples[-1][0] != t):
        record(t, y, closed)
    if outcome is None:
        if stop_at == "trigger":
            outcome = "triggered" if closed else "no_trigger"
        elif not closed:
            outcome = "no_trigger"
        else:
            inside = y[0] < y[4] + tab.closed.tip(y[2])
            outcome = "grasp" if inside else "trigger_no_hold"
        note = note or f"decided at the time limit of {t_max_s:g} s (not settled by then)"
        t_decided = t
    cols = list(zip(*samples)) if samples else [[] for _ in range(12)]
    series = {
        "t_s": cols[0], "ball_z_m": cols[1], "ball_v_m_s": cols[2], "psi_deg": [math.degrees(x) for x in cols[3]],
        "leaf_z_m": cols[4], "E_mech_J": cols[5], "E_lost_J": cols[6], "E_ball_J": cols[7],
        "E_leaf_kinetic_J": cols[8], "E_crease_J": cols[9], "psi_rate_deg_s": [math.degrees(x) for x in cols[10]],
        "leaf_v_m_s": cols[11],
    }
    del E0
    return DropResult(outcome, float(height_m), tab.offset_m * 1000.0, triggered, t_trigger, t_decided, impacts,
                      note, max_ov, series, {"steps": steps, "events": events, "evaluations": work[0]})
