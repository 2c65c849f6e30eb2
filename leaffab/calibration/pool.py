"""One calibration from replicate coupons: the fit of each specimen, their mean and their spread
(docs/model.md §7, "Several coupons").

Each file is calibrated on its own (:func:`~leaffab.calibration.calibrate.calibrate_file`). The
pooled stiffness per width and rest angle are the means over the specimens; their standard errors
are ``s / sqrt(n)`` with ``s`` the between-specimen standard deviation (which holds each file's fit
error as well as the specimen-to-specimen scatter). The spread itself, with its correlation, goes
into ``CAL.json`` under ``between_specimen`` so that a prediction for a leaf made like the coupons
uses it: ``leaffab predict``'s interval of h* is then a prediction interval,
``t(0.975, n - 1) sqrt(1 + 1/n)`` times the spread propagated through h* (docs/model.md §6, §7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from leaffab.calibration.calibrate import KAPPA_UNIT, CalibrationResult
from leaffab.errors import LeaffabError

SPREAD_KEY = "between_specimen"
"""The ``CAL.json`` key of the between-specimen spread (read by :mod:`leaffab.prediction.calibrated`)."""
COVERS = ("a crease of one more specimen made and tested like these: the between-specimen scatter (each "
          "file's fit error included) and the uncertainty of the mean")


def t95(dof: int) -> float:
    """Two-sided 95 % quantile of Student's t with ``dof`` degrees of freedom (scipy.special)."""
    from scipy.special import stdtrit

    return float(stdtrit(dof, 0.975))


@dataclass(frozen=True, eq=False)
class PooledCalibration:
    """The per-specimen fits and their mean and spread; ``to_json_dict()`` is the pooled ``CAL.json``."""

    specimens: tuple[CalibrationResult, ...] = field(repr=False)
    kappa_per_width: float
    kappa_per_width_sd: float
    rest_angle_deg: float
    rest_angle_sd_deg: float
    correlation: float | None
    warnings: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        return len(self.specimens)

    def to_json_dict(self) -> dict:
        n = self.n
        loss = [s.loss.value for s in self.specimens if s.loss is not None]
        doc = {
            "kappa_per_width": {"value": self.kappa_per_width, "stderr": self.kappa_per_width_sd / math.sqrt(n),
                                "unit": KAPPA_UNIT},
            "rest_angle": {"value": self.rest_angle_deg, "stderr": self.rest_angle_sd_deg / math.sqrt(n),
                           "unit": "deg"},
            SPREAD_KEY: {
                "n": n,
                "kappa_per_width": {"mean": self.kappa_per_width, "sd": self.kappa_per_width_sd, "unit": KAPPA_UNIT},
                "rest_angle": {"mean": self.rest_angle_deg, "sd": self.rest_angle_sd_deg, "unit": "deg"},
                "correlation": self.correlation,
                "t95": t95(n - 1),
                "covers": COVERS,
            },
            "specimens": [s.to_json_dict() for s in self.specimens],
            "warnings": list(self.warnings),
            "source": {"file": ", ".join(s.source_file for s in self.specimens),
                       "files": [{"file": s.source_file, "sha256": s.source_sha256} for s in self.specimens]},
        }
        if len(loss) == n:
            doc["loss_factor"] = {"value": float(np.mean(loss)),
                                  "stderr": float(np.std(loss, ddof=1)) / math.sqrt(n) if n > 1 else 0.0,
                                  "definition": "mean over the specimens of eta = (W_load - W_unload) / "
                                                "(W_load + W_unload) of the cycle each used",
                                  "specimens": n}
        return doc

    def summary(self) -> str:
        lines = [f"{self.n} specimens pooled (docs/model.md §7):"]
        for s in self.specimens:
            lines.append(f"  {s.source_file}: kappa_per_width {s.kappa_per_width:.4g} +- {s.kappa_per_width_stderr:.2g}"
                         f" {KAPPA_UNIT}, rest {s.rest_angle_deg:.2f} +- {s.rest_angle_stderr_deg:.2g} deg "
                         f"(cycle {s.cycle_used} of {s.cycles_found}, width {s.sample_width_mm:g} mm)")
        lines += [
            f"  mean kappa_per_width {self.kappa_per_width:.4g} {KAPPA_UNIT}, between-specimen sd "
            f"{self.kappa_per_width_sd:.2g} (stderr of the mean {self.kappa_per_width_sd / math.sqrt(self.n):.2g})",
            f"  mean rest angle      {self.rest_angle_deg:.2f} deg, between-specimen sd {self.rest_angle_sd_deg:.2g} deg "
            f"(stderr of the mean {self.rest_angle_sd_deg / math.sqrt(self.n):.2g})",
        ]
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)


def pool(results: list[CalibrationResult]) -> PooledCalibration:
    """Mean and between-specimen spread of replicate calibrations (at least two)."""
    if len(results) < 2:
        raise LeaffabError("pooling needs at least two test files (one per specimen)")
    seen: dict[str, str] = {}
    for r in results:
        if r.source_sha256 in seen:
            raise LeaffabError(f"{r.source_file} and {seen[r.source_sha256]} are the same data (identical files): "
                               "each specimen must be tested and given once")
        seen[r.source_sha256] = r.source_file
    k = np.array([r.kappa_per_width for r in results])
    rest = np.array([r.rest_angle_deg for r in results])
    sk, sr = float(np.std(k, ddof=1)), float(np.std(rest, ddof=1))
    corr = float(np.corrcoef(k, rest)[0, 1]) if len(results) >= 3 and sk > 0 and sr > 0 else None
    warnings = [f"{r.source_file}: {w}" for r in results for w in r.warnings]
    if len(results) < 3:
        warnings.append(f"only {len(results)} specimens: the spread has {len(results) - 1} degree of freedom, so the "
                        "prediction interval is wide (t = 12.7); test three or more")
    return PooledCalibration(tuple(results), float(k.mean()), sk, float(rest.mean()), sr, corr, tuple(warnings))
