"""The drop answer a user gets: "triggers from X, holds up to Y", with h* beside it as the
quasi-static bound, the band when asked for, and whether the calibration is synthetic
(docs/model.md §9). ``window``, ``predict``, ``report`` and ``build`` all take it from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from leaffab.dynamics import defaults as D
from leaffab.progress import silent

BAND_COVERS = ("each uncertain input at the ends of its stated range, one at a time (the calibration's stiffness "
               "and rest angle at +-1.96 standard errors; ball modulus and restitution, tip friction, plate "
               "restitution, crease loss factor and layer densities at their plausible ranges), both window ends "
               "found again; the band is the base less / plus the root-sum-square over the inputs of the larger "
               "shift below / above it: independent inputs, each range read as a ~95 % bound, to first order. "
               "It does not cover the model's own form (rigid panels, the uniform mode, a centred ball).")


@dataclass(frozen=True)
class DropInputs:
    """What a drop model is built from, as a command resolved it; ``as_built`` is the design's
    laminate as cut (:func:`leaffab.asbuilt.solve`), solved once for every model of a window, its
    band and the paper's solve (None: solved when first needed)."""

    calibration: object | None
    loss_factor: float | None
    loss_source: str | None
    loss_range: tuple[float, float]
    synthetic: bool
    ball_mass_g: float | None = None
    offset_mm: float = 0.0
    as_built: object | None = None
    fitted_ranges: tuple = ()
    """(drop_model keyword, (lo, hi)) of inputs fitted to drops (docs/model.md §10): their band
    uses the fitted interval instead of the plausible range."""


def _loss_range(value: float | None, stderr: float | None, synthetic: bool) -> tuple[float, float]:
    if value is None or synthetic or not stderr:
        return D.SYNTHETIC_LOSS_RANGE if synthetic else (D.LOSS_FACTOR_GUESS.low, D.LOSS_FACTOR_GUESS.high)
    from leaffab.prediction.threshold import Z95

    return max(0.0, value - Z95 * stderr), min(0.95, value + Z95 * stderr)


def drop_inputs(design, values, result, *, cal_json=None, synthetic: bool, ball_mass_g: float | None = None,
                offset_mm: float = 0.0, as_built=None) -> DropInputs:
    """The one place the drop model's inputs are resolved from a calibration already resolved
    (:func:`leaffab.prediction.calibrated.resolve_calibration`: ``values`` and the full ``result``
    of a test file's fit, or None): the crease loss factor is the design's ``[dynamics]
    loss_factor`` when it states one, else that calibration's, the fit's when it has one, else
    CAL.json ``loss_factor`` of ``cal_json`` (a malformed value is an error naming the file and key,
    even when the design's own wins), else none here (the guess, in
    :func:`leaffab.dynamics.model.drop_model`); its range for the band (docs/model.md §9)."""
    eta = src = stderr = None
    if values is not None and result is not None:
        loss = getattr(result, "loss", None)
        if loss is not None:
            eta, stderr, src = loss.value, loss.stderr, f"fitted by calibrate ({result.source_file})"
    elif values is not None and cal_json is not None:
        from leaffab.prediction.calibrated import loss_factor_and_stderr_from_cal_json

        loss = loss_factor_and_stderr_from_cal_json(cal_json)
        if loss is not None:
            (eta, stderr), src = loss, f"CAL.json loss_factor ({Path(cal_json).name})"
    if eta is not None and synthetic:
        src = f"{src}; SYNTHETIC data, so this value is made up"
    if design.dynamics.loss_factor is not None:
        # the key's default is the calibration's value: a design that states its own wins (README,
        # the drop model's inputs); its range for the band is the guess's, no uncertainty being known
        eta, stderr, src = float(design.dynamics.loss_factor), None, "design [dynamics] loss_factor"
    value = eta if eta is not None else design.dynamics.loss_factor
    return DropInputs(values, eta, src, _loss_range(value, stderr, synthetic), synthetic, ball_mass_g, offset_mm,
                      as_built)


def inputs_from_args(args, design, *, as_built=None, resolved=None) -> DropInputs:
    """The inputs of ``drop``, ``window``, ``predict``, ``report`` and ``tune --target-window`` from
    their command-line arguments: the calibration exactly as ``predict`` resolves it
    (:func:`leaffab.prediction.calibrated.resolve_calibration`; ``resolved``, its (values, result),
    when the caller has already resolved it, so a test file is fitted once), then :func:`drop_inputs`."""
    from leaffab.prediction.calibrated import resolve_calibration
    from leaffab.prediction.synthetic import run_is_synthetic

    calibration = getattr(args, "calibration", None)
    values, result = resolved if resolved is not None else resolve_calibration(
        design, calibration=calibration, no_calibration=getattr(args, "no_calibration", False))
    synthetic = values is not None and run_is_synthetic(args, design)
    return drop_inputs(design, values, result, cal_json=calibration if result is None else None, synthetic=synthetic,
                       ball_mass_g=getattr(args, "ball_mass", None), offset_mm=getattr(args, "offset_mm", 0.0) or 0.0,
                       as_built=as_built)


def inputs_from_design(design, values, result, *, as_built=None) -> DropInputs:
    """The inputs of ``build`` (and the report it writes): the design's own [calibration]."""
    from leaffab.prediction.synthetic import data_file_is_synthetic

    synthetic = design.calibration is not None and values is not None and data_file_is_synthetic(design.calibration.data)
    return drop_inputs(design, values, result, synthetic=synthetic, as_built=as_built)


def _solved(design, inputs: DropInputs) -> DropInputs:
    """``inputs`` with the design's laminate as cut, solved now if not yet (one solve for all the
    models that follow)."""
    if inputs.as_built is not None:
        return inputs
    from dataclasses import replace

    from leaffab.asbuilt import solve

    return replace(inputs, as_built=solve(design))


def build_model(design, inputs: DropInputs, **kw):
    from leaffab.dynamics.model import drop_model

    args = {"ball_mass_g": inputs.ball_mass_g, "loss_factor": inputs.loss_factor, "loss_source": inputs.loss_source,
            "offset_mm": inputs.offset_mm, "as_built": inputs.as_built, **kw}
    return drop_model(design, inputs.calibration, **args)


def input_table(design, model, loss_range=None) -> list[dict]:
    """Every drop-model input as used, with its range and source (the README table's rows)."""
    rows = [
        {"input": "crease loss factor", "value": model.loss_factor, "source": model.loss_source,
         **({"range": list(loss_range)} if loss_range is not None else {})},
        {"input": "ball modulus (MPa)", "value": model.modulus_MPa, "range": [D.BALL_MODULUS.low, D.BALL_MODULUS.high],
         "source": D.BALL_MODULUS.source},
        {"input": f"ball restitution at {model.restitution_speed_m_s:g} m/s", "value": model.restitution,
         "range": [D.BALL_RESTITUTION.low, D.BALL_RESTITUTION.high], "source": D.BALL_RESTITUTION.source},
        {"input": "tip friction on the plate", "value": model.friction,
         "range": [D.PLATE_FRICTION.low, D.PLATE_FRICTION.high], "source": D.PLATE_FRICTION.source},
        {"input": "leaf-plate restitution", "value": model.plate_restitution,
         "range": [D.PLATE_RESTITUTION.low, D.PLATE_RESTITUTION.high], "source": D.PLATE_RESTITUTION.source},
        {"input": "paper density (kg/m^3)", "value": D.PAPER_DENSITY.value,
         "range": [D.PAPER_DENSITY.low, D.PAPER_DENSITY.high], "source": D.PAPER_DENSITY.source},
        {"input": "adhesive density (kg/m^3)", "value": D.ADHESIVE_DENSITY.value,
         "range": [D.ADHESIVE_DENSITY.low, D.ADHESIVE_DENSITY.high], "source": D.ADHESIVE_DENSITY.source},
    ]
    return rows


def window_document(design, inputs: DropInputs, *, band: bool = False, progress=silent) -> dict:
    """The ``leaffab window --json`` object (keys fixed by the README's CLI reference)."""
    from leaffab.dynamics.window import capture_window, margin_height, paired_band, sensitivity
    from leaffab.prediction.threshold import predict

    inputs = _solved(design, inputs)
    cache: dict = {}
    progress("window: drop model")
    model = build_model(design, inputs, cache=cache)
    w = capture_window(model, progress=progress)
    pred = predict(design, inputs.calibration, ball_mass_g=model.ball_mass_kg * 1000, as_built=inputs.as_built)
    doc = {
        "h_trigger_m": w.h_trigger_m,
        "h_escape_m": w.h_escape_m,
        "escape_search_limit_m": w.escape_limit_m,
        "margin_height_m": margin_height(w),
        "sweep": w.sweep_json(),
        "sensitivity": [],
        "h_star_m": pred.threshold_height_m,
        "h_star_interval_m": list(pred.threshold_height_interval_m),
        "restitution": model.restitution,
        "loss_factor": model.loss_factor,
        "loss_factor_source": model.loss_source,
        "leaf_mass_g": model.tables.mass_kg * 1000,
        "ball_mass_g": model.ball_mass_kg * 1000,
        "ball_radius_mm": model.tables.ball_radius_m * 1000,
        "calibration_synthetic": inputs.synthetic,
        "inputs": input_table(design, model, inputs.loss_range),
        "design": design.name,
        "notes": list(model.notes),
    }
    if band and w.h_trigger_m is not None:
        def build(**kw):
            cal = kw.pop("calibration", inputs.calibration)
            from dataclasses import replace

            return build_model(design, replace(inputs, calibration=cal), cache=cache, **kw)

        rows = sensitivity(build, model, w, inputs.calibration, loss_range=inputs.loss_range, design=design,
                           progress=progress, ranges=dict(inputs.fitted_ranges))
        doc["sensitivity"] = [r.to_json_dict() for r in rows]
        doc["h_trigger_band_m"] = paired_band(w.h_trigger_m, rows, "h_trigger_m")
        doc["h_escape_band_m"] = paired_band(w.h_escape_m, rows, "h_escape_m")
        doc["band_covers"] = BAND_COVERS
    return doc


def answer_keys(doc: dict) -> dict:
    """The keys ``predict --json`` and report.json add: both ends (null when none was found, with the
    search limit), their bands when computed, and whether the calibration is synthetic."""
    out = {"h_trigger_m": doc["h_trigger_m"], "h_escape_m": doc["h_escape_m"],
           "escape_search_limit_m": doc["escape_search_limit_m"], "calibration_synthetic": doc["calibration_synthetic"]}
    for k in ("h_trigger_band_m", "h_escape_band_m"):
        if k in doc:
            out[k] = doc[k]
    return out


def _mm(v) -> str:
    return "none" if v is None else f"{v * 1000:.0f} mm"


def sentence(doc: dict) -> str:
    """"triggers from X, holds up to Y" in plain words (terminal; the report writes its own HTML)."""
    if doc["h_trigger_m"] is None:
        return "no drop up to 10 m triggers the grasp in the drop model"
    ht, he = doc["h_trigger_m"], doc["h_escape_m"]
    text = f"triggers from {_mm(ht)}"
    if "h_trigger_band_m" in doc:
        lo, hi = doc["h_trigger_band_m"]
        text += f" (band {_mm(lo)} to {_mm(hi)})"
    if he is None:
        text += (f", holds up to at least {_mm(doc['escape_search_limit_m'])} (no escape found up to the search limit; "
                 "the axisymmetric model cannot show a ball leaving sideways)")
    else:
        text += f", holds up to {_mm(he)}"
        if "h_escape_band_m" in doc and doc["h_escape_band_m"][0] is not None:
            lo, hi = doc["h_escape_band_m"]
            text += f" (band {_mm(lo)} to {_mm(hi) if hi is not None else 'beyond the limit'})"
    text += f"; quasi-static bound h* = {doc['h_star_m'] * 1000:.1f} mm"
    if doc["calibration_synthetic"]:
        text += " [calibration from SYNTHETIC data]"
    return text


def rounded(x: float) -> float:
    return float(f"{x:.3g}") if math.isfinite(x) else x


def report_window(design, inputs: DropInputs, *, band: bool = False, progress=silent) -> dict:
    """The window document the report shows: :func:`window_document`, and for the paper's prototype
    the verdict on its 360 mm drop (:mod:`leaffab.dynamics.paper`): where it falls, what the model
    says of the paper's escapes, and when the drop falls outside the band the value each input
    alone would need, inside its plausible range or not (solved only with the band: it takes a few
    seconds)."""
    from leaffab.dynamics import paper as P

    inputs = _solved(design, inputs)
    doc = window_document(design, inputs, band=band, progress=progress)
    if P.is_paper_prototype(design) and doc["h_trigger_m"] is not None:
        paper = {"height_m": P.PAPER_DROP_M, "outcome": "grasp", "verdict": P.verdict(doc),
                 "escape": P.escape_statement(doc)}
        outside = P.PAPER_DROP_M < (doc.get("h_trigger_band_m") or [doc["h_trigger_m"]])[0]
        if band and outside:
            cache: dict = {}
            rows = P.solve_for_paper(design, inputs, progress=progress,
                                     build=lambda inp, **kw: build_model(design, inp, cache=cache, **kw))
            paper["solutions"] = rows
            paper["conclusion"] = P.conclusion(rows, synthetic=inputs.synthetic)
        doc["paper"] = paper
    return doc
