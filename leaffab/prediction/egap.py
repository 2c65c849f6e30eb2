"""The E_Gap map of the paper's Fig 4c: ``E_Gap = (m g h - dE_g) / kappa_PET`` over drop height h
and the PET rest angle; E_Gap = 0 is the trigger line (docs/model.md §6)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leaffab.design import Design
from leaffab.errors import LeaffabError
from leaffab.prediction.calibrated import CalibrationValues, apply_calibration
from leaffab.prediction.design_pet import design_pet_values
from leaffab.prediction.threshold import G_M_PER_S2


@dataclass(frozen=True, eq=False)
class EGapMap:
    """``egap[i, j]`` at ``rest_angle_deg[i]`` and ``height_m[j]``, in mJ per (N mm/rad/mm).

    ``delta_E_g_J[i]`` is the barrier at each rest angle (NaN where not bistable) and
    ``threshold_height_m[i]`` the E_Gap = 0 line.
    """

    height_m: np.ndarray
    rest_angle_deg: np.ndarray
    delta_E_g_J: np.ndarray
    egap: np.ndarray
    kappa_per_width: float
    ball_mass_g: float

    @property
    def threshold_height_m(self) -> np.ndarray:
        return self.delta_E_g_J / (self.ball_mass_g / 1000.0 * G_M_PER_S2)


def egap_map(design: Design, calibration: CalibrationValues | None = None, *,
             height_m: np.ndarray | None = None, rest_angle_deg: np.ndarray | None = None, as_built=None) -> EGapMap:
    """E_Gap over heights (default 0 to 0.8 m) and PET rest angles (default 20 to 120 deg).

    The sweep varies the PET's rest angle on the laminate as cut: the covered lengths stay those
    of the design's cut files (docs/model.md §6), not those a laminate re-cut for each rest
    angle would have. ``as_built`` is that laminate (default :func:`leaffab.asbuilt.solve` of
    ``design``); a design leaffab cannot cut takes its upper-bound covered lengths, as its notes say."""
    from leaffab.asbuilt import solve
    from leaffab.energy.landscape import landscape_for_springs

    cal = calibration if calibration is not None else design_pet_values(design)
    if cal.kappa_per_width <= 0:
        raise LeaffabError("E_Gap map: the PET stiffness per width is 0, so E_Gap is undefined")
    h = np.linspace(0.0, 0.8, 161) if height_m is None else np.asarray(height_m, dtype=float)
    rest = np.arange(20.0, 120.0 + 1e-9, 1.0) if rest_angle_deg is None else np.asarray(rest_angle_deg, dtype=float)
    dEg = np.full(rest.shape, np.nan)
    ab = solve(design) if as_built is None else as_built
    for i, r in enumerate(rest):
        springs = ab.springs_of(apply_calibration(design, cal, rest_angle_deg=float(r)))
        ls = landscape_for_springs(springs, design.pattern.alpha_rad, points=1001)
        if ls.bistable:
            dEg[i] = ls.delta_E_g_J
    m = design.ball.mass_g / 1000.0
    egap_mJ = (m * G_M_PER_S2 * h[None, :] - dEg[:, None]) * 1000.0 / cal.kappa_per_width
    return EGapMap(h, rest, dEg, egap_mJ, cal.kappa_per_width, design.ball.mass_g)
