"""Applying a crease calibration to a design's PET creases (docs/model.md §6 and §7).

A calibration gives the sample's stiffness per width and its rest angle as a positive fold angle;
the crease it is applied to decides the sign: a mountain crease (boundary, outer main) rests at
minus that angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from leaffab.design import CreaseSpec, Design
from leaffab.errors import LeaffabError
from leaffab.inputfiles import check_regular, read_json_document

SECTION_OF_ROLE = {"boundary": "boundary", "main_inner": "main", "main_outer": "main", "sub": "sub"}
_SIGN = {"boundary": -1.0, "main": 1.0, "sub": 1.0}  # main: inner valley rests at +r, outer at -r
_ROLE_SIGN = {"boundary": -1.0, "main_inner": 1.0, "main_outer": -1.0, "sub": 1.0}  # mountains rest at -r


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
    except (KeyError, TypeError, ValueError, OverflowError, AttributeError) as exc:
        why = f"missing key {exc}" if isinstance(exc, KeyError) else "kappa_per_width and rest_angle need finite values"
        raise LeaffabError(f"{where}: not a leaffab calibration ({why})") from None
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


MAX_CAL_JSON_BYTES = 16 * 1024 * 1024
"""Largest CAL.json read (a 100-cycle calibration with its cycle table is about 60 kB)."""


def read_cal_json(path: Path) -> dict:
    """The JSON object of a CAL.json file; one line naming it when it is no such object (not UTF-8,
    not JSON, nested too deeply, an integer of thousands of digits)."""
    obj = read_json_document(path, what="calibration file", kind="calibration", max_bytes=MAX_CAL_JSON_BYTES)
    if not isinstance(obj, dict):
        raise LeaffabError(f"{path}: not a leaffab calibration (expected a JSON object)")
    return obj


def load_calibration(path: str | Path, design: Design | None = None) -> CalibrationValues:
    """A calibration from a CAL.json file, or from a test CSV calibrated on the fly with the
    design's ``[calibration]`` fixture values."""
    p = Path(path)
    if p.suffix.lower() == ".json":
        obj = read_cal_json(p)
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


def resolve_calibration(design: Design, *, calibration: str | Path | None = None, no_calibration: bool = False):
    """(calibration values, full calibration result or None) of a run: ``calibration`` (a CAL.json,
    or a test CSV calibrated with the design's ``[calibration]`` fixture), else the design's own
    ``[calibration]`` section unless ``no_calibration``; values None when the design's own crease
    values are used (the ``--calibration`` / ``--no-calibration`` options of the commands)."""
    if calibration and no_calibration:
        raise LeaffabError("--calibration and --no-calibration exclude each other")
    if calibration:
        path = Path(calibration)
        if path.suffix.lower() == ".json" or design.calibration is None:
            return load_calibration(path, design), None
        result = calibrate_with_fixture(path, design.calibration)
    elif no_calibration or design.calibration is None:
        return None, None
    else:
        result = design_calibration(design)
        path = design.calibration.data
    return from_cal_json(result.to_json_dict(), where=str(path)), result


def loss_factor_from_cal_json(path: str | Path) -> float | None:
    """The crease loss factor ``loss_factor.value`` of a CAL.json (docs/model.md §7), or None when
    the file has none; a value that is not a number in [0, 1) is an error naming the file and
    key, as for the stiffness in the same file."""
    loss = loss_factor_and_stderr_from_cal_json(path)
    return None if loss is None else loss[0]


def loss_factor_and_stderr_from_cal_json(path: str | Path) -> tuple[float, float] | None:
    """(``loss_factor.value``, ``loss_factor.stderr``) of a CAL.json, or None when the file has no
    loss factor (see :func:`loss_factor_from_cal_json`); a missing or null stderr is 0 (unknown),
    one that is not a finite number >= 0 is an error naming the file and key. The drop model's
    band takes the loss factor's range from the stderr (docs/model.md §9)."""
    p = Path(path)
    loss = read_cal_json(p).get("loss_factor")
    if loss is None:
        return None
    value = loss.get("value") if isinstance(loss, dict) else loss
    if value is None:
        return None
    eta = _number_or_nan(value)
    if not (math.isfinite(eta) and 0 <= eta < 1):
        key = "loss_factor.value" if isinstance(loss, dict) else "loss_factor"
        raise LeaffabError(f"{p}: {key} is {_short(value)}, not a loss factor in [0, 1); re-run 'leaffab calibrate'")
    raw = loss.get("stderr") if isinstance(loss, dict) else None
    stderr = 0.0 if raw is None else _number_or_nan(raw)
    if not (math.isfinite(stderr) and stderr >= 0):
        raise LeaffabError(f"{p}: loss_factor.stderr is {_short(raw)}, not a standard error >= 0; re-run "
                           "'leaffab calibrate'")
    return eta, stderr


def _number_or_nan(value) -> float:
    try:
        return float(value) if not isinstance(value, bool) else math.nan
    except (TypeError, ValueError, OverflowError):  # OverflowError: an integer beyond float range
        return math.nan


def _short(value) -> str:
    """``value`` as the file gave it, cut short (a CAL.json value may be a long string or list)."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def design_calibration(design: Design):
    """The full calibration result for the design's own ``[calibration]`` section, or None."""
    if design.calibration is None:
        return None
    data = Path(design.calibration.data)
    try:
        check_regular(data, what="test data file")
    except LeaffabError as exc:
        # Name the design and its key: a copied template's relative path breaks here, and the data
        # file's name alone does not tell the user which file to edit.
        raise LeaffabError(f"{design.source or design.name}: [calibration] data: {exc} (a relative path is "
                           "taken from the design file's folder)") from None
    return calibrate_with_fixture(data, design.calibration)


def apply_calibration(design: Design, cal: CalibrationValues, *, kappa_per_width: float | None = None,
                      rest_angle_deg: float | None = None) -> Design:
    """The design with every PET crease set to the calibrated spring, and no other crease.

    A section whose roles all carry PET (``[creases.boundary]``, ``[creases.main]`` when both main
    roles do) is replaced; a main role that carries PET while the other does not gets a spring of
    its own (a ``creases`` entry under the role's name, which the springs read before the section,
    docs/model.md §5), so the PET-less main crease keeps the design's values. ``kappa_per_width`` /
    ``rest_angle_deg`` override the calibration's values (used to propagate its standard errors and
    to sweep the rest angle). The laminate is not re-cut: :meth:`leaffab.asbuilt.AsBuilt.springs_of`
    puts the result on the covered lengths of the design as cut (docs/model.md §6).
    """
    if not design.pet.creases:
        raise LeaffabError(f"{design.source or design.name}: [pet] creases is empty, so a calibration has no crease to apply to")
    kpw = cal.kappa_per_width if kappa_per_width is None else kappa_per_width
    rest = cal.rest_angle_deg if rest_angle_deg is None else rest_angle_deg
    creases = dict(design.creases)
    pet = set(design.pet.creases)
    for role in design.pet.creases:
        section = SECTION_OF_ROLE[role]
        shared = {r for r, s in SECTION_OF_ROLE.items() if s == section}
        if shared <= pet:
            creases[section] = CreaseSpec(kappa=None, kappa_per_width=kpw, rest_angle_deg=_SIGN[section] * rest)
        else:
            creases[role] = CreaseSpec(kappa=None, kappa_per_width=kpw, rest_angle_deg=_ROLE_SIGN[role] * rest)
    return replace(design, creases=creases)
