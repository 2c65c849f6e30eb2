"""The drop height that triggers the grasp (docs/model.md §6).

The ball reaches the plate level exactly when the leaf passes the flat state, so its energy at
the barrier is ``E_ball = m g h`` and the threshold is ``h* = dE_g / (m g)``. The 95 % interval
propagates the calibration's standard errors (stiffness per width and rest angle, taken as
independent) linearly through dE_g.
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


def bistable_landscape(design: Design, *, points: int | None = None):
    """The design's uniform landscape; an error if it has no open stable state to trigger from."""
    from leaffab.energy.landscape import landscape

    ls = landscape(design) if points is None else landscape(design, points=points)
    if not ls.bistable:
        raise NotBistableError(
            f"{_where(design)}: the design is not bistable (stable states: {ls.stable_states}), so no drop "
            "height triggers a snap from an open to a closed state; check the rest angles and stiffnesses"
        )
    return ls


def delta_E_g_J(design: Design) -> float:
    """Energy to trigger the grasp, dE_g (J): the lower of the uniform landscape's barrier and the
    lowest over all rigid motions (:func:`trigger_barrier`, docs/model.md §4a)."""
    return float(trigger_barrier(design, bistable_landscape(design))[0])


def trigger_barrier(design: Design, ls):
    """The barrier to trigger ``design``'s grasp: ``(barrier_J, which, min_path)`` with ``which``
    ``"uniform"`` (the uniform landscape ``ls``'s dE_g) or ``"min_path"`` where the lowest path over
    all rigid motions (:func:`leaffab.paths.search.min_energy_path`) is a valid path with a lower
    peak (docs/model.md §4a)."""
    from leaffab.paths.search import min_energy_path

    mp = min_energy_path(design, ls, stability=False)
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


def _pet_widths(design: Design) -> tuple[float, ...]:
    from leaffab.energy.springs import springs_for

    s = springs_for(design)
    return tuple(float(s.w_eff_mm[i]) for i in sorted(s.perforations))


def predict(design: Design, calibration: CalibrationValues | None = None, *,
            ball_mass_g: float | None = None) -> Prediction:
    """Predict the drop-trigger height of ``design``.

    With a calibration, the PET creases take its stiffness per width and rest angle (signed by
    the crease's assignment); without one, the design's own crease values are used and the
    interval collapses to the point (no uncertainty is known). dE_g is the lower of the uniform
    path's barrier and the lowest over all rigid motions (:func:`trigger_barrier`, docs/model.md
    §4a); the search adds about 10 ms of CPU per dE_g for n <= 8 (benchmarks/bench_min_path.py).
    """
    mass = design.ball.mass_g if ball_mass_g is None else float(ball_mass_g)
    if not (math.isfinite(mass) and mass > 0):
        raise LeaffabError(f"--ball-mass: must be a finite mass > 0 g, got {mass:g}")
    used = design if calibration is None else apply_calibration(design, calibration)
    ls = bistable_landscape(used)
    barrier, which, mp = trigger_barrier(used, ls)
    h = threshold_height_m(barrier, mass)
    interval = (h, h)
    if calibration is not None:
        var = 0.0
        for name, value, err in (
            ("kappa_per_width", calibration.kappa_per_width, calibration.kappa_per_width_stderr),
            ("rest_angle_deg", calibration.rest_angle_deg, calibration.rest_angle_stderr_deg),
        ):
            if err <= 0:
                continue
            step = max(abs(value) * 1e-4, 1e-6)
            hi = delta_E_g_J(apply_calibration(design, calibration, **{name: value + step}))
            lo = delta_E_g_J(apply_calibration(design, calibration, **{name: value - step}))
            var += ((hi - lo) / (2 * step) * err) ** 2
        half = Z95 * threshold_height_m(math.sqrt(var), mass)
        interval = (h - half, h + half)
    return Prediction(
        threshold_height_m=h,
        threshold_height_interval_m=interval,
        delta_E_g_J=float(barrier),
        delta_E_r_J=float(ls.delta_E_r_J),
        xi=float(ls.xi),
        open_psi_deg=ls.open_min.psi_deg,
        closed_psi_deg=ls.closed_min.psi_deg,
        pet_w_eff_mm=_pet_widths(used),
        ball_mass_g=mass,
        calibration=calibration,
        design_name=design.name,
        uniform_barrier_J=float(ls.delta_E_g_J),
        min_path_barrier_J=None if mp is None else mp.barrier_J,
        min_path_psi_deg=None if mp is None else mp.peak_psi_deg,
        barrier_path=which,
        min_path_converged=None if mp is None else mp.converged,
    )
