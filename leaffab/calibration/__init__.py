"""Crease calibration from cyclic single-crease tests (DESIGN-NOTES section 7, issue 6)."""

from leaffab.calibration.calibrate import CalibrationResult, CycleFit, calibrate_design, calibrate_file

__all__ = ["CalibrationResult", "CycleFit", "calibrate_design", "calibrate_file"]
