"""Calibrate a crease from a cyclic single-crease test: stiffness per width and rest angle.

As in the paper (and docs/model.md §7): the linear torsion spring is fitted to the loading
branch of the last complete cycle; every earlier cycle is fitted too, to show whether the sample
has settled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from leaffab.calibration import cycles as cyc
from leaffab.calibration import fit
from leaffab.calibration.csvread import TestData, load_test
from leaffab.calibration.fixture import crease_moment_Nmm, fold_angle_rad
from leaffab.errors import LeaffabError

KAPPA_UNIT = "N*mm/rad/mm"
# The sample has not settled when the last SETTLE_SHARE of cycles still drift by more than this.
SETTLE_SHARE = 0.10
SETTLE_K_REL = 0.01
SETTLE_REST_DEG = 0.5
COLUMN_ROLES = ("displacement", "force", "cycle", "angle", "moment", "time")
# A crease test sample is millimetres to a metre wide; outside, the number is a unit mistake (and a
# subnormal width would make kappa_per_width overflow to inf).
MIN_WIDTH_MM, MAX_WIDTH_MM = 1e-3, 1e4
# The end of a loading branch below this share of its peak moment is a collapse, not a spring.
COLLAPSE_SHARE = 0.8
# Below this R^2 the loading branch is not the line M = k (rest - rho): an error naming the cycle.
MIN_R_SQUARED = 0.9
# Words for the direction of loading: the fixture of docs/model.md §7 compresses the coupon; a file
# that says it is a tensile test is described in its own words.
_LOADED = {"compression": ("compressed", "compression", "a crush test"),
           "tension": ("stretched", "tension", "a pull-to-break test")}


@dataclass(frozen=True)
class CycleFit:
    """The spring fitted to one cycle's loading branch."""

    number: int
    stiffness_Nmm_per_rad: float
    rest_angle_deg: float
    points: int


@dataclass(frozen=True, eq=False)
class Curves:
    """What the figure draws: every row's angle and moment, the cycles, and the fitted rows."""

    angle_rad: np.ndarray
    moment_Nmm: np.ndarray
    cycles: tuple[cyc.Cycle, ...]
    fitted_rows: np.ndarray


@dataclass(frozen=True)
class CalibrationResult:
    """A calibrated crease. ``to_json_dict()`` is the ``CAL.json`` contract."""

    kappa_per_width: float  # N*mm/rad per mm of width
    kappa_per_width_stderr: float
    rest_angle_deg: float  # positive fold angle: the sample's own rest state
    rest_angle_stderr_deg: float
    stiffness_Nmm_per_rad: float
    sample_width_mm: float
    cycles_found: int
    cycle_used: int
    points_fitted: int
    r_squared: float
    warnings: tuple[str, ...]
    source_file: str
    source_sha256: str
    cycle_fits: tuple[CycleFit, ...] = field(repr=False)
    curves: Curves = field(repr=False, compare=False)
    notes: tuple[str, ...] = ()  # how the data were read (for the summary, not the contract)
    loss: object = field(default=None, compare=False)  # leaffab.calibration.loss.LossFit or None

    def to_json_dict(self) -> dict:
        """The ``CAL.json`` / ``--json`` document (keys fixed by the README's CLI reference)."""
        return {
            "kappa_per_width": {"value": self.kappa_per_width, "stderr": self.kappa_per_width_stderr,
                                "unit": KAPPA_UNIT},
            "rest_angle": {"value": self.rest_angle_deg, "stderr": self.rest_angle_stderr_deg, "unit": "deg"},
            "stiffness_Nmm_per_rad": self.stiffness_Nmm_per_rad,
            "sample_width_mm": self.sample_width_mm,
            "cycles_found": self.cycles_found,
            "cycle_used": self.cycle_used,
            "points_fitted": self.points_fitted,
            "r_squared": self.r_squared,
            "warnings": list(self.warnings),
            "source": {"file": self.source_file, "sha256": self.source_sha256},
            **({"loss_factor": self.loss.to_json_dict()} if self.loss is not None else {}),
        }

    def summary(self) -> str:
        """A few lines with units, for the terminal."""
        lines = [
            f"{self.source_file}: cycle {self.cycle_used} of {self.cycles_found} complete cycles, "
            f"{self.points_fitted} points on its loading branch (R^2 = {self.r_squared:.4f})",
            f"  kappa_per_width  {self.kappa_per_width:.4g} +- {self.kappa_per_width_stderr:.2g} {KAPPA_UNIT}",
            f"  rest angle       {self.rest_angle_deg:.2f} +- {self.rest_angle_stderr_deg:.2g} deg",
            f"  stiffness k      {self.stiffness_Nmm_per_rad:.4g} N*mm/rad over {self.sample_width_mm:g} mm width",
        ]
        if self.loss is not None:
            lines.append(f"  loss factor      {self.loss.value:.3f} +- {self.loss.stderr:.2g} (hysteresis of cycle "
                         f"{self.loss.cycle}; drop damping)")
        lines += [f"  note: {n}" for n in self.notes]
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)


def _oriented(values: np.ndarray, loaded: np.ndarray) -> tuple[np.ndarray, bool]:
    """``values`` with the sign that makes them positive where the sample is most loaded."""
    flip = bool(np.median(values[loaded]) < 0)
    return (-values if flip else values), flip


def _require_varying(data: TestData, role: str, values: np.ndarray) -> None:
    """A channel that never changes measured nothing: refuse it rather than fit its constant."""
    where = str(data.path)
    if not np.any(values):
        raise LeaffabError(f"{where}: {data.label(role)} is zero in every row; nothing was measured")
    if float(np.ptp(values)) <= 1e-12 * float(np.max(np.abs(values))):
        raise LeaffabError(f"{where}: {data.label(role)} is constant ({values[0]:.6g} in every row); nothing "
                           "was measured, so there is nothing to fit")


def _angle_and_moment(data: TestData, *, flap_length_mm: float | None, initial_angle_deg: float | None,
                      notes: list[str]) -> tuple[np.ndarray, np.ndarray, str]:
    """Fold angle and crease moment of every row, and the role of the column the moment comes from.

    Positions are zeroed at the first row (machines write absolute crosshead positions) and the
    compression is the direction the position moves from there towards the most loaded rows, so the
    sign convention of the machine does not matter.
    """
    where = str(data.path)
    if data.displacement_mm is not None and data.force_N is not None and (
            flap_length_mm is not None or initial_angle_deg is not None
            or data.angle_rad is None or data.moment_Nmm is None):
        if flap_length_mm is None or initial_angle_deg is None:
            raise LeaffabError(f"{where}: displacement and force need the fixture: give --flap-length and "
                               "--initial-angle (or [calibration] flap_length_mm and initial_angle_deg)")
        force = data.force_N
        _require_varying(data, "force", force)
        _require_varying(data, "displacement", data.displacement_mm)
        loaded = np.abs(force) >= np.percentile(np.abs(force), 95)
        force, flipped_f = _oriented(force, loaded)
        disp = data.displacement_mm
        if disp[0] != 0:
            notes.append(f"{data.label('displacement')} was zeroed at the first row ({disp[0]:.6g} mm)")
            disp = disp - disp[0]
        disp, flipped_d = _oriented(disp, loaded)
        if flipped_f:
            notes.append(f"{data.label('force')} is negative in compression; its sign was flipped")
        if flipped_d:
            notes.append(f"{data.label('displacement')} decreases towards the loaded rows; compression was taken "
                         "as its decrease")
        rho = fold_angle_rad(disp, flap_length_mm=flap_length_mm,
                             initial_angle_rad=math.radians(initial_angle_deg), where=f"{where}: "
                             f"{data.label('displacement')}")
        return rho, crease_moment_Nmm(force, rho, flap_length_mm=flap_length_mm), "force"
    if data.angle_rad is not None and data.moment_Nmm is not None:
        moment = data.moment_Nmm
        _require_varying(data, "moment", moment)
        _require_varying(data, "angle", data.angle_rad)
        loaded = np.abs(moment) >= np.percentile(np.abs(moment), 95)
        moment, flipped = _oriented(moment, loaded)
        if flipped:
            notes.append(f"{data.label('moment')} is negative under load; its sign was flipped")
        angle = data.angle_rad
        if np.median(angle) < 0:
            angle = -angle
            notes.append(f"{data.label('angle')} is negative; the fold angle was taken as its magnitude")
        return angle, moment, "moment"
    if data.force_N is None and data.moment_Nmm is None:
        missing = "no force column (name it with --force-col)"
    elif data.force_N is not None:
        missing = "no displacement column (name it with --displacement-col)"
    elif data.angle_rad is None:
        missing = "a moment column but no angle column (name it with --angle-col)"
    else:  # pragma: no cover - every combination is covered above
        missing = "no usable columns"
    ignored = "".join(f"; {n}" for n in data.notes if "it was ignored as the" in n or "is named like the" in n)
    raise LeaffabError(f"{where}: {missing}{ignored}; the columns are {data.column_list or 'none'}{data.table_hint}")


def calibrate_file(path: str | Path, *, width_mm: float, flap_length_mm: float | None = None,
                   initial_angle_deg: float | None = None,
                   columns: dict[str, str | None] | None = None, sheet: str | None = None,
                   block: int | None = None, specimen: int | None = None,
                   assume_units: bool = False) -> CalibrationResult:
    """Calibrate a crease from a cyclic test export.

    Parameters
    ----------
    path
        CSV export with displacement and force (then ``flap_length_mm`` and ``initial_angle_deg``
        give the fixture of docs/model.md §7) or with fold angle and crease moment.
    width_mm
        Crease width of the sample; ``kappa_per_width = k / width_mm``.
    columns
        Role (``displacement``, ``force``, ``cycle``, ``angle``, ``moment``, ``time``) -> column
        name, for columns whose names are not recognised, or ``"none"`` to switch the role off.
    assume_units
        Fit even when the force, displacement, angle or moment column names no unit (its role's
        default, N, mm, deg or N mm, is then assumed); without it that is an error.

    Returns
    -------
    CalibrationResult
        Fit of ``M = k (rest - rho)`` on the loading branch of the last complete cycle.
    """
    p = Path(path)
    if not (width_mm > 0 and math.isfinite(width_mm)):
        raise LeaffabError(f"--width {width_mm:g}: the sample width must be > 0 mm")
    if not MIN_WIDTH_MM <= width_mm <= MAX_WIDTH_MM:
        raise LeaffabError(f"--width {width_mm:g}: a crease test sample is {MIN_WIDTH_MM:g} to {MAX_WIDTH_MM:g} mm "
                           "wide; check the unit (mm)")
    if flap_length_mm is not None and not (flap_length_mm > 0 and math.isfinite(flap_length_mm)):
        raise LeaffabError(f"--flap-length {flap_length_mm:g}: the flap length must be > 0 mm")
    if initial_angle_deg is not None and not 0 < initial_angle_deg < 180:
        raise LeaffabError(f"--initial-angle {initial_angle_deg:g}: the initial fold angle must be in "
                           "(0, 180) deg")
    unknown = set(columns or {}) - set(COLUMN_ROLES)
    if unknown:
        raise ValueError(f"unknown column roles {sorted(unknown)}")
    data = load_test(p, columns=columns, sheet=sheet, block=block, specimen=specimen)
    if data.rows < 3:
        raise LeaffabError(f"{p}: only {data.rows} data row{'s' if data.rows != 1 else ''}; a cyclic test "
                           f"needs many rows{data.table_hint}")
    notes: list[str] = []
    notes += data.notes
    angle, moment, measured = _angle_and_moment(data, flap_length_mm=flap_length_mm,
                                                initial_angle_deg=initial_angle_deg, notes=notes)
    _refuse_assumed_units(p, data, measured, assume_units, notes)
    cycles, cycle_notes, _source = cyc.split_cycles(-angle, data.cycle, source=data.cycle_source or "column")
    notes += cycle_notes
    complete = [c for c in cycles if c.complete]
    loaded, _mode, monotonic = _LOADED[data.mode or "compression"]
    if not complete:
        if len(cycles) <= 1:
            raise LeaffabError(f"{p}: no complete loading cycle found: {_motion_label(data, measured)} "
                               f"never goes back (a monotonic test such as {monotonic}); a cyclic test must load "
                               f"and unload the sample at least once{data.table_hint}")
        raise LeaffabError(f"{p}: no complete loading cycle found (the sample must be loaded and unloaded "
                           f"at least once){data.table_hint}")
    notes.append(f"{len(complete)} complete cycle{'s' if len(complete) != 1 else ''} found from the "
                 + {"column": "cycle column", "labels": "cycle labels"}.get(_source, "reversals of the motion"))
    warnings: list[str] = []
    if cycles[-1] is not complete[-1] and not cycles[-1].complete:
        warnings.append(f"the last cycle ({cycles[-1].number}) is incomplete and was dropped; cycle "
                        f"{complete[-1].number} was used")
    sigma = fit.noise_sigma(moment)
    fits: list[tuple[cyc.Cycle, fit.LineFit]] = []
    last = complete[-1]
    failure: fit.NoFit | None = None
    for c in complete:
        branch = c.loading
        f = fit.fit_loading(angle[branch], moment[branch],
                            floor_Nmm=fit.noise_floor(moment[branch], sigma_Nmm=sigma))
        if isinstance(f, fit.LineFit):
            fits.append((c, f))
        elif c is last:
            failure = f
    _refuse_spanning(p, data, last, -angle, _source)
    if failure is not None:
        raise LeaffabError(_no_fit_message(p, data, measured, last, failure))
    _refuse_collapse(p, data, measured, last, moment, loaded, monotonic)
    final = fits[-1][1]
    if final.r_squared < MIN_R_SQUARED:
        raise LeaffabError(
            f"{p}: cycle {last.number} ({_line_span(data, last)}): its loading branch is far from the line "
            f"M = k (rest - rho) (R^2 = {final.r_squared:.3f} < {MIN_R_SQUARED}); the crease does not behave as a "
            "linear spring over this range, so no stiffness is given (check the columns with `leaffab inspect`)")
    branch_rows = last.peak - last.start + 1
    if final.points < fit.FEW_POINTS:
        warnings.append(f"only {final.points} of the {branch_rows} rows of cycle {last.number}'s loading branch "
                        f"were fitted (fewer than {fit.FEW_POINTS}: the standard errors are themselves uncertain "
                        "by more than 17 %, and the rest angle is extrapolated); test more slowly or log faster")
    warnings = list(data.warnings) + warnings
    final = fits[-1][1]
    cycle_fits = tuple(CycleFit(c.number, f.stiffness_Nmm_per_rad, math.degrees(f.rest_rad), f.points)
                       for c, f in fits)
    warnings += _settling_warnings(cycle_fits)
    k = final.stiffness_Nmm_per_rad
    from leaffab.calibration.loss import fit_loss

    return CalibrationResult(
        kappa_per_width=k / width_mm,
        kappa_per_width_stderr=final.stiffness_stderr / width_mm,
        rest_angle_deg=math.degrees(final.rest_rad),
        rest_angle_stderr_deg=math.degrees(final.rest_stderr_rad),
        stiffness_Nmm_per_rad=k,
        sample_width_mm=float(width_mm),
        cycles_found=len(complete),
        cycle_used=last.number,
        points_fitted=final.points,
        r_squared=final.r_squared,
        warnings=tuple(warnings),
        source_file=p.name,
        source_sha256=data.sha256,
        cycle_fits=cycle_fits,
        curves=Curves(angle, moment, tuple(cycles), last.start + final.fitted),
        notes=tuple(notes),
        loss=fit_loss(angle, moment, cycles, last),
    )


def _motion_label(data: TestData, measured: str) -> str:
    return data.label("angle") if measured == "moment" else data.label("displacement")


def _line_span(data: TestData, c: cyc.Cycle) -> str:
    if data.lines is None or data.lines.size <= c.peak:
        return f"rows {c.start + 1} to {c.peak + 1}"
    return f"lines {int(data.lines[c.start])} to {int(data.lines[c.peak])}"


def _refuse_spanning(p: Path, data: TestData, last: cyc.Cycle, compression: np.ndarray, source: str) -> None:
    """A loading branch in which the motion turns back is more than one cycle: the cycle column does
    not number the cycles the machine ran, and a line through it would fit two branches at once."""
    turns = cyc.reversals_within(compression, last.start, last.peak)
    if turns:
        col = f" ({data.label('cycle')})" if "cycle" in data.columns else ""
        raise LeaffabError(
            f"{p}: cycle {last.number} ({_line_span(data, last)}): its loading branch turns back {turns} time"
            f"{'s' if turns != 1 else ''}, so it spans more than one loading cycle; the cycle "
            f"{'column' + col if source != 'reversals' else 'count'} does not match the motion (count the cycles "
            "from the reversals with --cycle-col none)")


def _refuse_assumed_units(p: Path, data: TestData, measured: str, assume: bool, notes: list[str]) -> None:
    """A fit in an assumed unit is off by the unit's factor (grams-force read as newtons: 100 times),
    so the force, displacement, angle and moment used must name their units, or the user says so."""
    used = ("force", "displacement") if measured == "force" else ("moment", "angle")
    from leaffab.readers.units import DEFAULT_UNIT
    from leaffab.readers.reading import QUANTITY

    assumed = [r for r in used if data.unit_sources.get(r) == "assumed"]
    if not assumed:
        return
    what = ", ".join(f"{data.label(r)} as {DEFAULT_UNIT[QUANTITY[r]]}" for r in assumed)
    if not assume:
        raise LeaffabError(f"{p}: the file names no unit for {what}; leaffab will not assume one (a force in gf read "
                           "as N is 100 times too stiff): write the unit in the header, e.g. 'Load (N)', or give "
                           "--assume-units to fit with these units")
    notes.append(f"units assumed (--assume-units): {what}")


def _refuse_collapse(p: Path, data: TestData, measured: str, last: cyc.Cycle, moment: np.ndarray,
                     loaded: str = "compressed", monotonic: str = "a crush test") -> None:
    """A loading branch whose moment falls well below its peak before the greatest load is a
    collapse (a crush test, a buckling flap, a torn or slipping sample), not the spring of
    docs/model.md §7."""
    m = moment[last.loading]
    if m.size < 10:
        return
    peak = float(np.percentile(m, 99))
    tail = float(np.median(m[-max(3, m.size // 50):]))
    if peak > 0 and tail < COLLAPSE_SHARE * peak:
        raise LeaffabError(
            f"{p}: cycle {last.number}: the {'moment' if measured == 'moment' else 'force'} in {data.label(measured)} "
            f"falls to {100 * tail / peak:.0f} % of its peak while the sample is still being {loaded}: a collapse "
            f"(the sample gives way, as in {monotonic}), not a crease spring; there is no spring to fit")


def _no_fit_message(p: Path, data: TestData, measured: str, last: cyc.Cycle, failure: fit.NoFit) -> str:
    col = data.label(measured)
    what = {"force": "force", "moment": "moment"}[measured]
    rows = last.peak - last.start + 1
    if failure.reason == "negative":
        return (f"{p}: cycle {last.number}: the {what} in {col} falls as the crease is folded further (a negative "
                "stiffness); check the sign of the columns and that this is a single-crease test")
    if failure.reason == "empty":
        return (f"{p}: cycle {last.number}: no row of its loading branch ({rows} rows) has {col} above the noise "
                f"floor; the platen never pressed the crease")
    if failure.reason == "flat":
        return f"{p}: cycle {last.number}: the fold angle does not change on its loading branch"
    return (f"{p}: cycle {last.number}: only {failure.points} rows of its loading branch ({rows} rows) have {col} "
            f"above the noise floor; at least {fit.MIN_POINTS} are needed to fit a line with standard errors")


def _settling_warnings(cycle_fits: tuple[CycleFit, ...]) -> list[str]:
    """Warn when the last 10 % of cycles still drift by > 1 % in k or > 0.5 deg in the rest angle."""
    n = max(2, math.ceil(SETTLE_SHARE * len(cycle_fits)))
    if len(cycle_fits) < 3:
        return [] if len(cycle_fits) > 1 else ["only one cycle was fitted; whether the sample has settled "
                                               "cannot be checked"]
    window = cycle_fits[-n:]
    numbers = np.array([c.number for c in window])
    k = np.array([c.stiffness_Nmm_per_rad for c in window])
    rest = np.array([c.rest_angle_deg for c in window])
    dk = fit.drift(numbers, k) / k[-1]
    drest = fit.drift(numbers, rest)
    out = []
    span = f"cycles {window[0].number}-{window[-1].number}"
    if abs(dk) > SETTLE_K_REL:
        out.append(f"the sample has not settled: k drifts by {100 * dk:+.1f} % over {span} (more than "
                   f"{100 * SETTLE_K_REL:g} %)")
    if abs(drest) > SETTLE_REST_DEG:
        out.append(f"the sample has not settled: the rest angle drifts by {drest:+.2f} deg over {span} (more "
                   f"than {SETTLE_REST_DEG:g} deg)")
    return out


def calibrate_design(design) -> CalibrationResult:
    """Run the calibration a design names in ``[calibration]`` (its ``data`` path is already resolved)."""
    cal = design.calibration
    if cal is None:
        raise LeaffabError(f"{design.source or '<design>'}: [calibration]: the design names no calibration data")
    return calibrate_file(cal.data, width_mm=cal.width_mm, flap_length_mm=cal.flap_length_mm,
                          initial_angle_deg=cal.initial_angle_deg,
                          columns={r: getattr(cal, f"{r}_col", None) for r in COLUMN_ROLES},
                          assume_units=bool(getattr(cal, "assume_units", False)))
