"""What one drop simulation needs (docs/model.md §9): the leaf tables, the ball and plate contact
laws, the losses, the leaf's rest state and the energy bounds that decide an outcome early.

The one place where the design, its calibration and its springs become a drop model: every command
(``drop``, ``window``, ``predict``, ``report``, ``build``, ``tune --target-window``) builds it here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from leaffab.dynamics import contact
from leaffab.dynamics import defaults as D
from leaffab.dynamics.leaf import G, LeafTables, leaf_geometry, leaf_tables
from leaffab.dynamics.materials import mass_model
from leaffab.errors import LeaffabError

DEFAULT_LOSS_FACTOR = D.LOSS_FACTOR_GUESS.value
"""Crease loss factor used when neither the design nor the calibration gives one (a GUESS)."""

PLATE_SINK_M = 1e-4
"""The plate is rigid; its contact is regularised by a Hertz-type penalty ``K_p delta^(3/2)``
with ``K_p`` set so that the whole weight of leaf and ball on one vertex sinks it 0.1 mm (a test
doubles it and finds h_trigger moved by < 1 %)."""

MAX_STATIC_OVERLAP = 0.1
"""Largest overlap, as a fraction of the ball's radius, the ball may sink into a rigid flat under its
own weight for the model to be built. Hertz's law (``F = (4/3) E* sqrt(R) delta^1.5``) is the
small-overlap limit of elastic contact (Johnson, *Contact Mechanics*, 1985, §4.2: contact radius
small against R); a ball that sinks a tenth of its radius at rest sinks far more on impact, and the
integration then runs without end through a contact the law no longer describes. The prototype's
foam ball sinks 0.4 % of its radius."""

DECISION_MARGIN_J = 1e-6
"""An energy bound decides an outcome only with this margin (1 uJ, 1e-5 of the prototype's
barrier), far above the integration's energy error (< 1e-9 J, tests/test_dynamics.py)."""


@dataclass(frozen=True, eq=False)
class DropModel:
    """A leaf (tables along the uniform path), the ball, the plate, the losses; SI units."""

    tables: LeafTables
    ball_mass_kg: float
    ball_K: float  # Hertz constant of the ball on a rigid flat, N / m^1.5
    ball_c: float  # Hunt-Crossley damping, s/m
    plate_K: float
    plate_c: float
    friction: float
    loss_factor: float
    loss_source: str
    restitution: float
    restitution_speed_m_s: float
    modulus_MPa: float
    plate_restitution: float
    open_psi_rad: float  # the leaf at rest on the plate, with its weight
    rest_z_O_m: float
    closed_psi_rad: float
    flat_bound_J: float  # no state with less energy reaches psi = 0
    flat_bound_leaf_J: float  # the same for the leaf alone (without the ball)
    cross_bound_J: float  # no closed state with less energy has the ball's centre at the tips' height
    design_name: str
    inputs: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    """The as-built model's notes (a design leaffab cannot cut, a fixed point that did not converge)."""

    @property
    def leaf_weight_N(self) -> float:
        return self.tables.mass_kg * G


def _plate_energy(tables: LeafTables, branch, psi: float, z_O: float, K: float) -> float:
    """Plate contact energy of the leaf at (psi, z_O): (2/5) K delta^(5/2) per vertex below the plate."""
    u = 0.0
    if z_O < 0:
        u += 0.4 * K * (-z_O) ** 2.5
    for h, n in zip(branch.heights, tables.counts[1:]):
        x = z_O + h(psi)
        if x < 0:
            u += n * 0.4 * K * (-x) ** 2.5
    return u


def _rest_z(tables, branch, psi, K, weight):
    """z_O at which the plate carries ``weight`` at psi (bisection; the force falls as z_O rises)."""
    low = min([0.0] + [h(psi) for h in branch.heights])
    hi = -low
    lo = hi - 1.0

    def force(z):
        f = K * (-z) ** 1.5 if z < 0 else 0.0
        for h, n in zip(branch.heights, tables.counts[1:]):
            x = z + h(psi)
            if x < 0:
                f += n * K * (-x) ** 1.5
        return f

    for _ in range(64):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if force(mid) > weight else (lo, mid)
    return 0.5 * (lo + hi)


def _rest_state(tables: LeafTables, K: float, guess: float) -> tuple[float, float]:
    """The leaf at rest on the plate without friction: the minimum over psi of crease + gravity +
    plate energy with z_O at its equilibrium (golden section near the crease-only minimum)."""
    b = tables.open
    W = tables.mass_kg * G

    def energy(psi):
        z = _rest_z(tables, b, psi, K, W)
        return b.crease(psi) + W * (z + b.com(psi)) + _plate_energy(tables, b, psi, z, K)

    lo, hi = max(b.psi_lo, guess - 0.3), min(-1e-6, guess + 0.3)
    g = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = energy(x1), energy(x2)
    for _ in range(60):
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = energy(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = energy(x2)
    psi = 0.5 * (lo + hi)
    return psi, _rest_z(tables, b, psi, K, W)


def ball_leaf_energy(branch, psi: float, s: float, K: float, R: float) -> float:
    """Hertz energy of the ball (centre s above O) against every panel it overlaps."""
    u = 0.0
    for pc in branch.panels:
        d = pc.distance(psi, s)
        if d < R:
            u += pc.count * 0.4 * K * (R - d) ** 2.5
    return u


def _cross_bound(tables: LeafTables, m: float, K_ball: float, K_plate: float) -> float:
    """Lowest potential energy of a closed leaf with the ball's centre at the height of the lowest
    tip (the set every path between "inside" and "outside" crosses): crease + gravity + the ball's
    Hertz energy there + the least the plate contact can give (docs/model.md §9). Minimum over
    1000 psi points of the closed branch (6 per table cell)."""
    b = tables.closed
    M = tables.mass_kg
    R = tables.ball_radius_m
    floor = contact.resting_energy_floor((M + m) * G, K_plate)
    best = math.inf
    n = 1000
    for i in range(n + 1):
        psi = b.psi_lo + (b.psi_hi - b.psi_lo) * i / n
        tip = b.tip(psi)
        low = min([0.0] + [h(psi) for h in b.heights])
        v = (b.crease(psi) + M * G * b.com(psi) + m * G * tip + ball_leaf_energy(b, psi, tip, K_ball, R)
             - (M + m) * G * low + floor)
        best = min(best, v)
    return best


def static_overlap_m(mass_kg: float, radius_m: float, E_star_Pa: float) -> float:
    """How far the ball sinks into a rigid flat under its own weight: ``m g = K delta^1.5`` with
    Hertz's ``K = (4/3) E* sqrt(R)`` (docs/model.md §9)."""
    return (mass_kg * G / contact.hertz_constant(E_star_Pa, radius_m)) ** (2.0 / 3.0)


def _require_small_overlap(where, mass_kg: float, mass_key: str, radius_m: float, E_MPa: float, poisson: float) -> None:
    """Refuse a ball Hertz's law cannot describe (:data:`MAX_STATIC_OVERLAP`), naming its inputs."""
    delta = static_overlap_m(mass_kg, radius_m, contact.effective_modulus_Pa(E_MPa * 1e6, poisson))
    if delta > MAX_STATIC_OVERLAP * radius_m:
        raise LeaffabError(
            f"{where}: the ball would sink {delta * 1000:.3g} mm ({100 * delta / radius_m:.0f} % of its radius) into a "
            f"flat under its own weight, more than the {100 * MAX_STATIC_OVERLAP:.0f} % the drop model's Hertz contact "
            f"describes: {mass_key} {mass_kg * 1000:g} g is too heavy for [ball] radius_mm {radius_m * 1000:g} and "
            f"modulus_MPa {E_MPa:g} (docs/model.md §9)")


def resolve_loss(design, loss_factor=None, loss_source=None) -> tuple[float, str]:
    if loss_factor is not None:
        return float(loss_factor), loss_source or "given"
    if design.dynamics.loss_factor is not None:
        return design.dynamics.loss_factor, "design [dynamics] loss_factor"
    return DEFAULT_LOSS_FACTOR, "default (a guess)"


def drop_model(design, calibration=None, *, ball_mass_g: float | None = None, loss_factor: float | None = None,
               loss_source: str | None = None, restitution: float | None = None, modulus_MPa: float | None = None,
               friction: float | None = None, plate_restitution: float | None = None, density_scale: float = 1.0,
               kind_scale: dict | None = None, offset_mm: float = 0.0, points: int | None = None,
               plate_stiffness_scale: float = 1.0, cache: dict | None = None, as_built=None) -> DropModel:
    """Build the model of ``design`` (calibrated as ``predict`` does when ``calibration`` is given)
    on its laminate as cut (``as_built``, default :func:`leaffab.asbuilt.solve` of ``design``).

    Keyword values override the design's (``[ball]``, ``[dynamics]``); the loss factor comes from
    ``loss_factor`` (a fitted CAL.json value), else the design's ``[dynamics] loss_factor``, else
    :data:`DEFAULT_LOSS_FACTOR`. ``cache`` (a dict) keeps the geometry tables between models of
    the same design and ball (the band's perturbed models).
    """
    from leaffab.asbuilt import solve
    from leaffab.prediction.calibrated import apply_calibration
    from leaffab.prediction.threshold import bistable_landscape

    ab = solve(design) if as_built is None else as_built
    used = design if calibration is None else apply_calibration(design, calibration)
    ls = bistable_landscape(used, as_built=ab)
    mass = design.ball.mass_g if ball_mass_g is None else float(ball_mass_g)
    if not (math.isfinite(mass) and mass > 0):
        raise LeaffabError(f"{'[ball] mass_g' if ball_mass_g is None else '--ball-mass'}: must be a finite mass > 0 g, "
                           f"got {mass:g}")
    if not (math.isfinite(offset_mm) and 0 <= abs(offset_mm) <= 0.9 * design.pattern.L1_mm):
        raise LeaffabError(f"--offset-mm: must lie within 0.9 L1 = {0.9 * design.pattern.L1_mm:g} mm of O, "
                           f"got {offset_mm:g}")
    eta, src = resolve_loss(design, loss_factor, loss_source)
    e = design.ball.restitution if restitution is None else float(restitution)
    e_p = design.dynamics.plate_restitution if plate_restitution is None else float(plate_restitution)
    mu = design.dynamics.plate_friction if friction is None else float(friction)
    E_MPa = design.ball.modulus_MPa if modulus_MPa is None else float(modulus_MPa)
    where = design.source or design.name
    for ok, key, value in ((0 <= e <= 1, "[ball] restitution", e), (0 <= e_p <= 1, "[dynamics] plate_restitution", e_p),
                           (0 <= eta < 1, "[dynamics] loss_factor", eta), (mu >= 0, "[dynamics] plate_friction", mu),
                           (E_MPa > 0, "[ball] modulus_MPa", E_MPa)):
        if not ok:
            raise LeaffabError(f"{where}: {key}: {value:g} is outside the drop model's range (docs/model.md §9)")
    mass_key = "[ball] mass_g" if ball_mass_g is None else "--ball-mass"
    _require_small_overlap(where, mass / 1000.0, mass_key, design.ball.radius_mm / 1000.0, E_MPa,
                           design.ball.poisson_ratio)
    pattern = ab.pattern
    springs = ab.springs_of(used)
    kw = {} if points is None else {"points": points}
    key = (design.ball.radius_mm, float(offset_mm), points)
    geometry = None if cache is None else cache.get(key)
    if geometry is None:
        geometry = leaf_geometry(pattern, ball_radius_mm=design.ball.radius_mm, offset_mm=offset_mm, **kw)
        if cache is not None:
            cache[key] = geometry
    tables = leaf_tables(pattern, springs, mass_model(design, density_scale=density_scale, kind_scale=kind_scale),
                         ball_radius_mm=design.ball.radius_mm, loss_factor=eta, offset_mm=offset_mm,
                         geometry=geometry, **kw)
    m = mass / 1000.0
    R = tables.ball_radius_m
    E_star = contact.effective_modulus_Pa(E_MPa * 1e6, design.ball.poisson_ratio)
    K_ball = contact.hertz_constant(E_star, R)
    c_ball = contact.damping_for_restitution(e, design.ball.restitution_speed_m_s)
    K_plate = plate_stiffness_scale * (tables.mass_kg + m) * G / PLATE_SINK_M ** 1.5
    c_plate = contact.damping_for_restitution(e_p, design.dynamics.plate_restitution_speed_m_s)
    psi0, z0 = _rest_state(tables, K_plate, ls.open_min.psi_rad)
    M = tables.mass_kg
    flat_leaf = (tables.open.crease(0.0) + M * G * tables.open.com(0.0)
                 + contact.resting_energy_floor(M * G, K_plate * tables.vertex_count))
    flat = flat_leaf + m * G * R + contact.resting_energy_floor(m * G, K_ball)
    cross = _cross_bound(tables, m, K_ball, K_plate)
    inputs = {"loss_factor": eta, "restitution": e, "modulus_MPa": E_MPa, "friction": mu, "plate_restitution": e_p,
              "density_scale": density_scale, "kind_scale": dict(kind_scale or {})}
    return DropModel(tables, m, K_ball, c_ball, K_plate, c_plate, mu, eta, src, e,
                     design.ball.restitution_speed_m_s, E_MPa, e_p, psi0, z0, ls.closed_min.psi_rad, flat, flat_leaf,
                     cross, design.name, inputs, ab.notes)
