"""The drop height that triggers the grasp (docs/model.md §6).

The ball reaches the plate level exactly when the leaf passes the flat state, so its energy at
the barrier is ``E_ball = m g h`` and the threshold is ``h* = dE_g / (m g)``. The 95 % interval
propagates the calibration's uncertainty linearly through dE_g: one file's standard errors (stiffness
per width and rest angle, taken as independent), or for replicate coupons their between-specimen
spread as a prediction interval (docs/model.md §7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from leaffab.design import Design
from leaffab.errors import LeaffabError
from leaffab.prediction.calibrated import CalibrationValues, apply_calibration

G_M_PER_S2 = 9.80665
Z95 = 1.959963984540054


@dataclass(frozen=True)
class Prediction:
    """The threshold and the landscape numbers it rests on (SI: m, J)."""

    threshold_height_m: float
    threshold_height_interval_m: tuple[float, float]
    delta_E_g_J: float
    delta_E_r_J: float
    xi: float
    open_psi_deg: float
    closed_psi_deg: float
    pet_w_eff_mm: tuple[float, ...]
    ball_mass_g: float
    calibration: CalibrationValues | None
    design_name: str
    as_built: dict | None = None
    notes: tuple[str, ...] = ()
    uniform_barrier_J: float | None = None
    min_path_barrier_J: float | None = None
    min_path_psi_deg: float | None = None
    barrier_path: str = "uniform"
    min_path_converged: bool | None = None

    def to_json_dict(self) -> dict:
        """The object ``leaffab predict --json`` prints (keys fixed by the README's CLI reference).

        ``delta_E_g_J`` is the barrier h* rests on: the lower of ``uniform_barrier_J`` (the uniform
        path's) and ``min_path_barrier_J`` (the lowest over all rigid motions); ``barrier_path``
        says which (``uniform`` or ``min_path``).
        """
        return {
            "threshold_height_m": self.threshold_height_m,
            "threshold_height_interval_m": list(self.threshold_height_interval_m),
            "delta_E_g_J": self.delta_E_g_J,
            "delta_E_r_J": self.delta_E_r_J,
            "xi": self.xi,
            "open_psi_deg": self.open_psi_deg,
            "closed_psi_deg": self.closed_psi_deg,
            "pet_w_eff_mm": list(self.pet_w_eff_mm),
            "ball_mass_g": self.ball_mass_g,
            "calibration": None if self.calibration is None else self.calibration.to_json_dict(),
            "design": self.design_name,
            "as_built": self.as_built,
            "notes": list(self.notes),
            "uniform_barrier_J": self.uniform_barrier_J,
            "min_path_barrier_J": self.min_path_barrier_J,
            "min_path_psi_deg": self.min_path_psi_deg,
            "barrier_path": self.barrier_path,
            "min_path_converged": self.min_path_converged,
        }


class NotBistableError(LeaffabError):
    """The design has no open stable state to trigger from, so it has no threshold."""


def _where(design: Design) -> str:
    return str(design.source) if design.source is not None else design.name


def bistable_landscape(design: Design, *, points: int | None = None, as_built=None):
    """The design's uniform landscape on the laminate as cut (``as_built``, default
    :func:`leaffab.asbuilt.solve` of ``design``; ``design`` may differ from it in crease values);
    an error if it has no open stable state to trigger from."""
    from leaffab.asbuilt import landscape

    ls = landscape(design, points=points, as_built=as_built)
    if not ls.bistable:
        raise NotBistableError(
            f"{_where(design)}: the design is not bistable (stable states: {ls.stable_states}), so no drop "
            "height triggers a snap from an open to a closed state; check the rest angles and stiffnesses"
        )
    return ls


def delta_E_g_J(design: Design, *, as_built=None) -> float:
    """Energy to trigger the grasp, dE_g (J): the lower of the uniform landscape's barrier and the
    lowest over all rigid motions (:func:`trigger_barrier`, docs/model.md §4a), both on the laminate
    as cut (``as_built``, as :func:`bistable_landscape`)."""
    from leaffab.asbuilt import solve

    ab = solve(design) if as_built is None else as_built
    return float(trigger_barrier(design, bistable_landscape(design, as_built=ab), as_built=ab)[0])


def trigger_barrier(design: Design, ls, *, as_built):
    """The barrier to trigger ``design``'s grasp: ``(barrier_J, which, min_path)`` with ``which``
    ``"uniform"`` (the uniform landscape ``ls``'s dE_g) or ``"min_path"`` where the lowest path over
    all rigid motions (:func:`leaffab.paths.search.min_energy_path`) is a valid path with a lower
    peak (docs/model.md §4a). Both paths use the springs of ``design`` on the laminate as cut
    (``as_built``, docs/model.md §8), the springs ``ls`` was made with."""
    from leaffab.paths.search import min_energy_path

    mp = min_energy_path(design, ls, springs=as_built.springs_of(design), stability=False)
    if mp is not None and mp.valid and mp.lower_than_uniform:
        return mp.barrier_J, "min_path", mp
    return float(ls.delta_E_g_J), "uniform", mp


def threshold_height_m(delta_e_g_J: float, ball_mass_g: float) -> float:
    """``h* = dE_g / (m g)`` in m, for dE_g in J and the ball mass in g.

    Examples
    --------
    >>> round(threshold_height_m(0.081005899, 22.3), 6)
    0.370417
    """
    return delta_e_g_J / (ball_mass_g / 1000.0 * G_M_PER_S2)


def _pet_widths(springs) -> tuple[float, ...]:
    return tuple(float(springs.w_eff_mm[i]) for i in sorted(springs.perforations))


def interval_covers(calibration) -> str:
    """What the 95 % interval of h* (:func:`_half_width_J`) propagates, in a few words."""
    if calibration is None:
        return "no calibration: the design's own values, no uncertainty"
    if calibration.spread is not None:
        return "the pooled calibration's between-specimen spread only (a prediction interval)"
    return "the calibration fit's standard errors only"


def _half_width_J(design: Design, calibration: CalibrationValues, *, as_built, which: str = "min_path") -> float:
    """Half-width of the 95 % interval of dE_g, by linear propagation (central differences) of
    the calibration's uncertainty, on the laminate as cut (``as_built``: a calibration changes the
    crease values, not the cut, docs/model.md §6).

    ``which`` is the path that sets the barrier (:func:`trigger_barrier`). Where it is the uniform
    path, the perturbed barriers are the uniform landscape's: the lowest barrier is a minimum over
    paths attained there, so to first order it changes as the barrier along that path does (the
    envelope theorem; the uniform path's states do not depend on the crease values), and the
    lowest-path search is not repeated for the four perturbed designs (docs/model.md §6).

    One calibration file: its fit's standard errors, independent, times z = 1.96 (a confidence
    interval of h* for the calibrated crease). A pooled calibration (docs/model.md §7): the
    between-specimen spread with its correlation, times ``t(0.975, n - 1) sqrt(1 + 1/n)`` (a
    prediction interval for a leaf whose creases are made like the coupons; its creases are taken as
    one specimen, all alike, which is the wider case).
    """
    spread = calibration.spread
    if spread is None:
        errs = (calibration.kappa_per_width_stderr, calibration.rest_angle_stderr_deg)
        corr, factor = 0.0, Z95
    else:
        from scipy.special import stdtrit

        errs = (spread.kappa_per_width_sd, spread.rest_angle_sd_deg)
        corr = spread.correlation or 0.0
        factor = float(stdtrit(spread.n - 1, 0.975)) * math.sqrt(1.0 + 1.0 / spread.n)
    def barrier(d):
        if which == "uniform":
            return float(bistable_landscape(d, as_built=as_built).delta_E_g_J)
        return delta_E_g_J(d, as_built=as_built)

    grads = []
    for name, value, err in (("kappa_per_width", calibration.kappa_per_width, errs[0]),
                             ("rest_angle_deg", calibration.rest_angle_deg, errs[1])):
        if err <= 0:
            grads.append(0.0)
            continue
        step = max(abs(value) * 1e-4, 1e-6)
        hi, lo = (barrier(apply_calibration(design, calibration, **{name: value + d}))
                  for d in (step, -step))
        grads.append((hi - lo) / (2 * step) * err)
    var = grads[0] ** 2 + grads[1] ** 2 + 2 * corr * grads[0] * grads[1]
    return factor * math.sqrt(max(var, 0.0))


def predict(design: Design, calibration: CalibrationValues | None = None, *,
            ball_mass_g: float | None = None, as_built=None) -> Prediction:
    """Predict the drop-trigger height of ``design``.

    With a calibration, the PET creases take its stiffness per width and rest angle (signed by
    the crease's assignment) on the laminate as cut (``as_built``, default
    :func:`leaffab.asbuilt.solve` of ``design``); without one, the design's own crease values are
    used and the interval collapses to the point (no uncertainty is known). The as-built model's
    notes (a design leaffab cannot cut, a fixed point that did not converge) travel with the result.
    dE_g is the lower of the uniform path's barrier and the lowest over all rigid motions
    (:func:`trigger_barrier`, docs/model.md §4a); the search adds about 10 ms of CPU per dE_g for
    n <= 8 (benchmarks/bench_min_path.py).
    """
    from leaffab.asbuilt import solve

    mass = design.ball.mass_g if ball_mass_g is None else float(ball_mass_g)
    if not (math.isfinite(mass) and mass > 0):
        raise LeaffabError(f"--ball-mass: must be a finite mass > 0 g, got {mass:g}")
    ab = solve(design) if as_built is None else as_built
    used = design if calibration is None else apply_calibration(design, calibration)
    ls = bistable_landscape(used, as_built=ab)
    barrier, which, mp = trigger_barrier(used, ls, as_built=ab)
    h = threshold_height_m(barrier, mass)
    interval = (h, h)
    if calibration is not None:
        half = threshold_height_m(_half_width_J(design, calibration, as_built=ab, which=which), mass)
        interval = (h - half, h + half)
    return Prediction(
        threshold_height_m=h,
        threshold_height_interval_m=interval,
        delta_E_g_J=float(barrier),
        delta_E_r_J=float(ls.delta_E_r_J),
        xi=float(ls.xi),
        open_psi_deg=ls.open_min.psi_deg,
        closed_psi_deg=ls.closed_min.psi_deg,
        pet_w_eff_mm=_pet_widths(ab.springs_of(used)),
        ball_mass_g=mass,
        calibration=calibration,
        design_name=design.name,
        as_built=ab.as_json(),
        notes=ab.notes,
        uniform_barrier_J=float(ls.delta_E_g_J),
        min_path_barrier_J=None if mp is None else mp.barrier_J,
        min_path_psi_deg=None if mp is None else mp.peak_psi_deg,
        barrier_path=which,
        min_path_converged=None if mp is None else mp.converged,
    )
