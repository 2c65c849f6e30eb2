"""Applying a crease calibration to a design's PET creases (docs/model.md §6 and §7).

A calibration gives the sample's stiffness per width and its rest angle as a positive fold angle;
the crease it is applied to decides the sign: a mountain crease (boundary, outer main) rests at
minus that angle.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

from leaffab.design import CreaseSpec, Design
from leaffab.errors import LeaffabError
from leaffab.inputfiles import read_input

SECTION_OF_ROLE = {"boundary": "boundary", "main_inner": "main", "main_outer": "main", "sub": "sub"}
_SIGN = {"boundary": -1.0, "main": 1.0, "sub": 1.0}  # main: inner valley rests at +r, outer at -r


SPREAD_KEY = "between_specimen"
"""The CAL.json key of a pooled calibration's between-specimen spread (``leaffab calibrate A B C``,
docs/model.md §7): ``{"n", "kappa_per_width": {"mean", "sd", "unit"}, "rest_angle": {"mean", "sd",
"unit"}, "correlation", "t95", "covers"}``."""


@dataclass(frozen=True)
class Spread:
    """Between-specimen standard deviations of replicate coupons (n specimens) and the correlation
    of their stiffness and rest angle (None when unknown: fewer than three specimens)."""

    n: int
    kappa_per_width_sd: float
    rest_angle_sd_deg: float
    correlation: float | None = None

    def to_json_dict(self) -> dict:
        return {"n": self.n, "kappa_per_width_sd": self.kappa_per_width_sd,
                "rest_angle_sd_deg": self.rest_angle_sd_deg, "correlation": self.correlation}


@dataclass(frozen=True)
class CalibrationValues:
    """Stiffness per width (N mm/rad/mm) and rest angle (deg, positive) with standard errors, and
    for a pooled calibration the between-specimen spread."""

    kappa_per_width: float
    kappa_per_width_stderr: float
    rest_angle_deg: float
    rest_angle_stderr_deg: float
    source: str
    spread: Spread | None = None

    def to_json_dict(self) -> dict:
        return {
            "kappa_per_width": {"value": self.kappa_per_width, "stderr": self.kappa_per_width_stderr,
                                "unit": "N*mm/rad/mm"},
            "rest_angle": {"value": self.rest_angle_deg, "stderr": self.rest_angle_stderr_deg, "unit": "deg"},
            "source": self.source,
            **({SPREAD_KEY: self.spread.to_json_dict()} if self.spread is not None else {}),
        }


def from_cal_json(obj: dict, *, where: str) -> CalibrationValues:
    """Read the values leaffab needs from a CAL.json object (``leaffab calibrate`` output)."""
    try:
        kpw = obj["kappa_per_width"]
        rest = obj["rest_angle"]
        values = (float(kpw["value"]), float(kpw.get("stderr") or 0.0), float(rest["value"]),
                  float(rest.get("stderr") or 0.0))
    except (KeyError, TypeError, ValueError) as exc:
        raise LeaffabError(f"{where}: not a leaffab calibration (missing or bad key {exc})") from None
    names = ("kappa_per_width.value", "kappa_per_width.stderr", "rest_angle.value", "rest_angle.stderr")
    for key, v in zip(names, values):
        if not math.isfinite(v):
            raise LeaffabError(f"{where}: {key} is {v!r}, not a finite number; re-run 'leaffab calibrate'")
    if values[0] < 0 or not 0 <= values[2] <= 180:
        raise LeaffabError(f"{where}: kappa_per_width must be >= 0 and rest_angle in [0, 180] deg")
    src = obj.get("source")
    label = src.get("file", where) if isinstance(src, dict) else where
    return CalibrationValues(*values, source=str(label), spread=_spread(obj.get(SPREAD_KEY), where))


def _spread(obj, where: str) -> Spread | None:
    if obj is None:
        return None
    try:
        n = int(obj["n"])
        sk, sr = float(obj["kappa_per_width"]["sd"]), float(obj["rest_angle"]["sd"])
        r = obj.get("correlation")
        r = None if r is None else float(r)
    except (KeyError, TypeError, ValueError) as exc:
        raise LeaffabError(f"{where}: {SPREAD_KEY}: not a between-specimen spread (missing or bad key {exc})") from None
    if n < 2 or not (math.isfinite(sk) and math.isfinite(sr) and sk >= 0 and sr >= 0) or (
            r is not None and not (math.isfinite(r) and -1 <= r <= 1)):
        raise LeaffabError(f"{where}: {SPREAD_KEY}: needs n >= 2, finite sd >= 0 and a correlation in [-1, 1]; "
                           "re-run 'leaffab calibrate'")
    return Spread(n, sk, sr, r)


def load_calibration(path: str | Path, design: Design | None = None) -> CalibrationValues:
    """A calibration from a CAL.json file, or from a test CSV calibrated on the fly with the
    design's ``[calibration]`` fixture values."""
    p = Path(path)
    if p.suffix.lower() == ".json":
        try:
            obj = json.loads(read_input(p, what="calibration file").decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise LeaffabError(f"{p}: not a JSON calibration file: {exc}") from None
        if not isinstance(obj, dict):
            raise LeaffabError(f"{p}: not a leaffab calibration (expected a JSON object)")
        return from_cal_json(obj, where=str(p))
    cal = design.calibration if design is not None else None
    if cal is None:
        raise LeaffabError(
            f"{p}: calibrating a CSV needs the fixture values; give them in the design's [calibration] "
            "section (width_mm, ...) or run 'leaffab calibrate' first and pass its CAL.json"
        )
    return from_cal_json(calibrate_with_fixture(p, cal).to_json_dict(), where=str(p))


def calibrate_with_fixture(path: str | Path, cal):
    """Calibrate test file ``path`` with the fixture values of a ``[calibration]`` section."""
    from leaffab.calibration import calibrate_file

    return calibrate_file(path, **_fixture_kwargs(cal))


def _fixture_kwargs(cal) -> dict:
    kw = {"width_mm": cal.width_mm, "flap_length_mm": cal.flap_length_mm, "initial_angle_deg": cal.initial_angle_deg}
    columns = {k: getattr(cal, f"{k}_col") for k in ("displacement", "force", "cycle", "angle", "moment")}
    kw["columns"] = {k: v for k, v in columns.items() if v}
    return kw


def design_calibration(design: Design):
    """The full calibration result for the design's own ``[calibration]`` section, or None."""
    if design.calibration is None:
        return None
    data = Path(design.calibration.data)
    if not data.is_file():
        # Name the design and its key: a copied template's relative path breaks here, and the data
        # file's name alone does not tell the user which file to edit.
        what = "is a folder" if data.is_dir() else "does not exist"
        raise LeaffabError(f"{design.source or design.name}: [calibration] data: {data} {what} (a relative path is "
                           "taken from the design file's folder)")
    return calibrate_with_fixture(data, design.calibration)


def apply_calibration(design: Design, cal: CalibrationValues, *, kappa_per_width: float | None = None,
                      rest_angle_deg: float | None = None) -> Design:
    """The design with every PET crease section set to the calibrated spring.

    ``kappa_per_width`` / ``rest_angle_deg`` override the calibration's values (used to propagate
    its standard errors and to sweep the rest angle).
    """
    if not design.pet.creases:
        raise LeaffabError(f"{design.source or design.name}: [pet] creases is empty, so a calibration has no crease to apply to")
    kpw = cal.kappa_per_width if kappa_per_width is None else kappa_per_width
    rest = cal.rest_angle_deg if rest_angle_deg is None else rest_angle_deg
    creases = dict(design.creases)
    for role in design.pet.creases:
        section = SECTION_OF_ROLE[role]
        creases[section] = CreaseSpec(kappa=None, kappa_per_width=kpw, rest_angle_deg=_SIGN[section] * rest)
    return replace(design, creases=creases, cut_from=design.cut_from or design)
