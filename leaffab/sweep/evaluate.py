"""The one evaluation of a design that sweeps and ``design-for`` share (docs/model.md §11):
design -> one row of the results table.

For each design, in this order, each step recorded even when a later one cannot run:

1. **cuts**: ``leaffab cut`` would write its files (:func:`leaffab.asbuilt.fabricate`,
   the thickness rule, the combs, the PET bond, the kerf, the sheet; docs/model.md §8); else the
   refusal and its short reason. A design the schema refuses does not cut either.
2. **size**: the flat leaf's bounding box and its radius (the farthest vertex from O; each cell is
   convex and contains O, so folding never takes a point farther from O than this, docs/model.md §2).
3. **landscape**: dE_g, dE_r, xi and the quasi-static threshold h* = dE_g / (m g) (docs/model.md §5,
   §6), with the calibration applied as ``predict`` applies it.
4. **window**: h_trigger and h_escape of the drop model (docs/model.md §9) and the leaf's mass; with
   ``band``, the band of each end too.

The evaluation does not depend on a drop height: a row of a sweep serves any later question, and
``design-for`` computes its margin from the row (:mod:`leaffab.designfor.objective`).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import asdict, dataclass, fields
from typing import Any

EVALUATION_VERSION = "3"
"""Part of every row's identity: a results file written by an evaluation of another version is not
reused by a resumed run."""


@dataclass(frozen=True)
class Inputs:
    """What an evaluation depends on besides the design: the calibration values applied to the PET
    creases (None: the design's own crease values), the crease loss factor, where it comes from and
    its range for the band, whether the calibration is synthetic, and whether to compute the bands
    of the window's ends. Resolved once per run as ``window`` resolves them
    (:func:`leaffab.dynamics.answer.inputs_from_args`, :func:`from_drop_inputs`)."""

    calibration: Any = None
    loss_factor: float | None = None
    loss_source: str | None = None
    band: bool = False
    loss_range: tuple[float, float] | None = None
    synthetic: bool = False
    fitted_ranges: tuple = ()
    """(drop-model keyword, (lo, hi)) of the inputs fitted to drops: their band uses the fitted
    interval (docs/model.md §10)."""

    def identity(self) -> dict:
        cal = None if self.calibration is None else self.calibration.to_json_dict()
        out = {"calibration": cal, "loss_factor": self.loss_factor, "band": self.band,
               "loss_range": None if self.loss_range is None else list(self.loss_range), "synthetic": self.synthetic}
        if self.fitted_ranges:  # absent otherwise, so a store written before keeps its identity
            out["fitted_ranges"] = [[k, list(r)] for k, r in self.fitted_ranges]
        return out

    def drop_inputs(self):
        """The drop model's inputs (:class:`leaffab.dynamics.answer.DropInputs`)."""
        from leaffab.dynamics import defaults as D
        from leaffab.dynamics.answer import DropInputs

        loss_range = self.loss_range or (D.LOSS_FACTOR_GUESS.low, D.LOSS_FACTOR_GUESS.high)
        return DropInputs(self.calibration, self.loss_factor, self.loss_source, tuple(loss_range), self.synthetic,
                          fitted_ranges=tuple(self.fitted_ranges))


def from_drop_inputs(d, *, band: bool = False) -> Inputs:
    """:class:`Inputs` from a resolved :class:`leaffab.dynamics.answer.DropInputs`."""
    return Inputs(calibration=d.calibration, loss_factor=d.loss_factor, loss_source=d.loss_source, band=band,
                  loss_range=tuple(d.loss_range), synthetic=d.synthetic, fitted_ranges=tuple(d.fitted_ranges))


def inputs_for_keys(inputs: Inputs, keys, *, fit=None, where: str) -> Inputs:
    """``inputs`` for designs that set ``keys`` themselves (swept by ``sweep``, pinned by
    ``design-for --fix``). A key the drops fit ``fit`` fits is refused, naming ``where`` and the key:
    the fit's value would silently win. A set crease loss factor is each design's own
    (docs/model.md §9), so the calibration's, which ``inputs`` would put over it, is dropped."""
    from dataclasses import replace

    from leaffab.errors import LeaffabError

    if fit is not None:
        clash = sorted(set(keys) & set(fit.values))
        if clash:
            raise LeaffabError(f"{where} {clash[0]}: the drops fit {fit.path.name} fits this key; leave it out, or run "
                               "without the fit")
    if "dynamics.loss_factor" in keys:
        return replace(inputs, loss_factor=None, loss_source=None)
    return inputs


@dataclass(frozen=True)
class Evaluation:
    """One row (SI units in the names: m, J, g, mm). ``None`` marks a value the design does not
    have (no window without a barrier) or that was not computed (bands without ``band``);
    ``note`` says why."""

    cuts: bool
    refusal: str
    refusal_reason: str
    bistable: bool | None
    h_star_m: float | None
    delta_E_g_J: float | None
    delta_E_r_J: float | None
    xi: float | None
    h_trigger_m: float | None
    h_escape_m: float | None
    escape_limit_m: float | None
    h_trigger_band_lo_m: float | None
    h_trigger_band_hi_m: float | None
    h_escape_band_lo_m: float | None
    h_escape_band_hi_m: float | None
    leaf_mass_g: float | None
    leaf_radius_mm: float | None
    leaf_width_mm: float | None
    leaf_height_mm: float | None
    note: str

    def as_dict(self) -> dict:
        return asdict(self)


RESULT_COLUMNS: tuple[tuple[str, str], ...] = tuple(
    (f.name, {"cuts": "bool", "bistable": "bool", "refusal": "str", "refusal_reason": "str", "note": "str"}
     .get(f.name, "float")) for f in fields(Evaluation))
"""(column, type) of every evaluated column, in table order."""


def _empty(**given) -> Evaluation:
    values = {f.name: None for f in fields(Evaluation)}
    values.update(cuts=False, refusal="", refusal_reason="", note="")
    values.update(given)
    return Evaluation(**values)


def leaf_size_mm(design) -> tuple[float, float, float]:
    """(radius, width, height) of the flat leaf in mm: the farthest vertex from O and the
    bounding box of the crease pattern."""
    import numpy as np

    from leaffab.pattern import pattern_for

    pattern = pattern_for(design)
    x0, y0, x1, y1 = pattern.bounds_mm
    radius = float(np.max(np.hypot(pattern.vertices_mm[:, 0], pattern.vertices_mm[:, 1])))
    return radius, x1 - x0, y1 - y0


def leaf_mass_g(design) -> float:
    """The leaf's mass (g) from its area and crease lengths: panel areal density x the pattern's
    area ``2 n L2 sin(alpha) (L1 + Lo)`` (docs/model.md §2) plus the stiffener's line density x the
    length of every PET crease (docs/model.md §9). The drop model integrates the same masses panel
    by panel; a test holds the two routes together."""
    from leaffab.dynamics.materials import mass_model
    from leaffab.pattern import pattern_for

    mm = mass_model(design)
    pattern = pattern_for(design)
    lengths = pattern.edge_lengths_mm
    line_mm = sum(float(lengths[e]) for e, role in enumerate(pattern.edges_role) if role in mm.stiffener_roles)
    return (mm.panel_kg_m2 * pattern.area_mm2 * 1e-6 + mm.stiffener_kg_m * line_mm * 1e-3) * 1000.0


def _finite(v) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def evaluate_design(design, inputs: Inputs) -> Evaluation:
    """Evaluate ``design`` (see the module docstring) on one as-built model
    (:func:`leaffab.asbuilt.solve`, docs/model.md §8), solved once and shared by the cut check,
    the landscape and every drop model of the window and its band. A refusal of the design by the
    cut check or the model is recorded in the row, never raised."""
    from dataclasses import replace

    from leaffab.asbuilt import fabricate, solve
    from leaffab.asbuilt.design_space import reason_of
    from leaffab.dynamics.answer import build_model
    from leaffab.errors import LeaffabError
    from leaffab.prediction.threshold import NotBistableError, predict

    try:
        as_built = solve(design)
    except LeaffabError as exc:  # a design the as-built model refuses outright (e.g. no hinge layer)
        return _empty(refusal=str(exc), refusal_reason=reason_of(str(exc)), note=str(exc))
    try:
        fabricate(design, suggest=False, as_built=as_built)  # what leaffab cut does, without its files
        refusal = None
    except LeaffabError as exc:
        refusal = str(exc)
    row: dict[str, Any] = {"cuts": refusal is None, "refusal": refusal or "",
                           "refusal_reason": "" if refusal is None else reason_of(refusal)}
    notes = []
    try:
        row["leaf_radius_mm"], row["leaf_width_mm"], row["leaf_height_mm"] = leaf_size_mm(design)
        row["leaf_mass_g"] = leaf_mass_g(design)
    except LeaffabError as exc:
        notes.append(str(exc))
        return _empty(**row, note="; ".join(notes))
    try:
        pred = predict(design, inputs.calibration, as_built=as_built)
    except NotBistableError as exc:
        return _empty(**row, bistable=False, note=str(exc))
    except LeaffabError as exc:
        return _empty(**row, note=str(exc))
    row.update(bistable=True, h_star_m=pred.threshold_height_m, delta_E_g_J=pred.delta_E_g_J,
               delta_E_r_J=pred.delta_E_r_J, xi=pred.xi)
    drop = replace(inputs.drop_inputs(), as_built=as_built)
    cache: dict = {}
    try:
        model = build_model(design, drop, cache=cache)
        window = _window(model)
    except LeaffabError as exc:
        return _empty(**row, note=str(exc))
    row.update(h_trigger_m=window.h_trigger_m, h_escape_m=window.h_escape_m, escape_limit_m=window.escape_limit_m,
               leaf_mass_g=model.tables.mass_kg * 1000.0)
    if window.h_trigger_m is None:
        notes.append(f"no drop up to {window.escape_limit_m:g} m triggers the grasp")
    elif window.h_escape_m is None:
        notes.append(f"no drop up to {window.escape_limit_m:g} m escapes (the search limit)")
    if inputs.band and window.h_trigger_m is not None:
        trigger_band, escape_band = _band(design, drop, model, window, cache)
        if trigger_band is not None:
            row["h_trigger_band_lo_m"], row["h_trigger_band_hi_m"] = trigger_band
        if escape_band is not None:
            row["h_escape_band_lo_m"], row["h_escape_band_hi_m"] = escape_band
    return _empty(**row, note="; ".join(notes))


def _window(model):
    from leaffab.dynamics.window import capture_window

    return capture_window(model)


def band_source() -> str:
    """What the band of each end covers (docs/model.md §9, §11): the drop model's own band."""
    from leaffab.dynamics.answer import BAND_COVERS

    return BAND_COVERS


def _band(design, drop, model, window, cache):
    """The band of each end as ``window --band`` computes it (leaffab.dynamics.window.sensitivity
    and paired_band: each uncertain input at its range ends, one at a time, root-sum-square of the
    shifts below and above); an end without a value, or a band end the search did not find (an
    escape band with no top), is None, the other end kept."""
    from dataclasses import replace

    from leaffab.dynamics.answer import build_model
    from leaffab.dynamics.window import paired_band, sensitivity

    def build(**kw):
        cal = kw.pop("calibration", drop.calibration)
        return build_model(design, replace(drop, calibration=cal), cache=cache, **kw)

    rows = sensitivity(build, model, window, drop.calibration, loss_range=drop.loss_range, design=design,
                       ranges=dict(drop.fitted_ranges))

    def pair(base, key):
        if base is None:
            return None
        got = paired_band(base, rows, key)
        if got is None:
            return None
        return tuple(None if v is None or not math.isfinite(v) else float(v) for v in got)

    return pair(window.h_trigger_m, "h_trigger_m"), pair(window.h_escape_m, "h_escape_m")


# -- tasks: what a worker gets and gives back ------------------------------------------------------

@dataclass(frozen=True)
class Task:
    """One row to evaluate: the base design's TOML table and file, the values set on it, the
    inputs. Everything a worker needs travels in the task: a worker on another machine reads no
    file."""

    row: int
    row_id: str
    base_data: dict
    base_source: str | None
    values: tuple[tuple[str, Any], ...]
    inputs: Inputs


def row_id(base_data: dict, values: dict, inputs: Inputs) -> str:
    """The identity of a row: a SHA-256 over the base design's table, the values set on it, the
    inputs and :data:`EVALUATION_VERSION`; equal ids mean equal rows."""
    body = json.dumps({"base": base_data, "values": values, "inputs": inputs.identity(),
                       "version": EVALUATION_VERSION}, sort_keys=True, default=str, allow_nan=False)
    return hashlib.sha256(body.encode("utf-8")).hexdigest()[:32]


def design_of(task: Task):
    """The task's design: the base table with its values set, validated as a design file is."""
    from pathlib import Path

    from leaffab.design.loader import design_from_dict
    from leaffab.sweep.keys import with_values

    data = with_values(task.base_data, dict(task.values))
    return design_from_dict(data, source=None if task.base_source is None else Path(task.base_source))


def evaluate_task(task: Task) -> tuple[int, str, dict]:
    """(row, row id, the row's evaluated columns) for one task; a design the schema refuses is a
    row that does not cut, with the loader's message as its refusal."""
    from leaffab.atomic import pause_point
    from leaffab.errors import LeaffabError

    _count(task)
    pause_point(f"sweep-evaluate-{task.row}")  # the interruption test holds one row mid-evaluation
    try:
        design = design_of(task)
    except LeaffabError as exc:
        return task.row, task.row_id, _empty(refusal=str(exc), refusal_reason="invalid design",
                                             note="the design file would be refused").as_dict()
    try:
        result = evaluate_design(design, task.inputs)
    except Exception as exc:  # a bug met on one design must not lose the other rows: recorded, reported
        text = f"internal error ({type(exc).__name__}: {exc})"
        result = _empty(refusal=f"not evaluated: {text}", refusal_reason="internal error", note=text)
    return task.row, task.row_id, result.as_dict()


def _count(task: Task) -> None:
    """With ``LEAFFAB_TEST_EVALUATIONS=FILE``, append the row id of every evaluation to FILE (one
    line, one O_APPEND write, so concurrent workers do not interleave): how the resume test counts
    evaluations independently of what the run reports."""
    path = os.environ.get("LEAFFAB_TEST_EVALUATIONS")
    if path:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{task.row_id}\n".encode())
        finally:
            os.close(fd)
