"""The full build of one design: every output file in one folder.

``pattern.fold`` / ``pattern.svg`` (crease pattern), ``<layer>.dxf`` / ``<layer>.svg`` for every
layer with ``manifest.json`` and ``assembly.md`` (cut files), ``calibration.json`` /
``calibration.svg`` (when the design has a ``[calibration]`` section), ``prediction.json`` (when the
design is bistable, so that a drop can trigger it: h* and the capture window of docs/model.md §9), and
``report.html`` with its sidecar ``report.json``.

All outputs are rendered in memory first and then published as one set by
:func:`leaffab.atomic.publish_folder` (staged, then moved into place; the files of an earlier build
that this one does not make are removed), so an error or a signal in any step leaves the folder
holding either the complete old build or the complete new one.
"""

from __future__ import annotations

import json
from pathlib import Path

from leaffab import atomic
from leaffab.design import Design


def _json(obj) -> bytes:
    return (json.dumps(obj, indent=1, allow_nan=False) + "\n").encode()


def output_names(design: Design, *, formats=("dxf", "svg")) -> tuple[str, ...]:
    """The file names :func:`build` may write into its folder (checked before any work)."""
    names = ["pattern.fold", "pattern.svg", "manifest.json", "assembly.md", "prediction.json", "report.html",
             "report.json", atomic.RECORD]
    names += [f"{layer.name}.{fmt}" for layer in design.layers for fmt in formats]
    if design.calibration is not None:
        names += ["calibration.json", "calibration.svg"]
    return tuple(names)


def build_outputs(design: Design, *, formats=("dxf", "svg"), fold_to: str | None = None, dxf_version: str = "R2010",
                  progress=lambda message: None, space_grid: int | None = None,
                  drops_fit=None) -> tuple[dict[str, bytes], list[str]]:
    """(file name -> contents for every output, notes for the user) of :func:`build`.

    ``formats`` and ``dxf_version`` are those of ``leaffab cut``; ``fold_to`` that of ``leaffab
    pattern`` (None: the closed stable state); ``space_grid`` the report's design-space grid;
    ``drops_fit`` the drops fit whose values ``design`` holds (docs/model.md §10), used by the
    window, labelled in prediction.json and shown in the report. The design's laminate is solved
    once (:func:`leaffab.asbuilt.solve`) and every output uses it."""
    from leaffab.asbuilt import fabricate, solve
    from leaffab.exports.fold_target import chosen_fold_target, target_fold_angles_rad, target_fold_json
    from leaffab.fabrication.cutset import cut_outputs
    from leaffab.fabrication.shop import shop_plan
    from leaffab.pattern import pattern_for
    from leaffab.pattern.svg import crease_pattern_svg
    from leaffab.prediction.calibrated import design_calibration, from_cal_json
    from leaffab.prediction.threshold import NotBistableError, predict
    from leaffab.report.document import make_report

    notes: list[str] = []
    progress("crease pattern")
    pattern = pattern_for(design)
    ab = solve(design, pattern=pattern)
    title = f"{design.name} crease pattern"
    target, note = chosen_fold_target(design, fold_to, as_built=ab)
    if note:
        notes.append(note)
    outputs = {
        "pattern.fold": target_fold_json(pattern, target, title=title).encode(),
        "pattern.svg": crease_pattern_svg(pattern, title=title,
                                          fold_angles_rad=target_fold_angles_rad(pattern, target.psi_rad)),
    }
    progress("cut files")
    fab = fabricate(design, as_built=ab)
    shop = shop_plan(fab)  # one shop plan (and its weeding) for the cut files and the report
    cut = cut_outputs(design, fab=fab, formats=formats, dxf_version=dxf_version, plan=shop)
    clash = sorted(set(cut) & set(outputs))
    if clash:
        raise AssertionError(f"cut files collide with other outputs: {clash}")
    outputs.update(cut)
    from leaffab.fabrication.manifest import manifest_notes

    notes += manifest_notes(json.loads(cut["manifest.json"]))

    values = result = None
    if design.calibration is not None:
        progress("calibration")
        from leaffab.calibration.plot import calibration_figure

        result = design_calibration(design)
        values = from_cal_json(result.to_json_dict(), where=str(design.calibration.data))
        outputs["calibration.json"] = _json(result.to_json_dict())
        outputs["calibration.svg"] = calibration_figure(result, fmt="svg")
    else:
        notes.append("no [calibration] section: the PET creases use the design's own stiffness and rest angle")

    progress("prediction")
    window = None
    try:
        pred = predict(design, values, as_built=ab)
        from leaffab.dropfit.use import fitted_drop_inputs
        from leaffab.dynamics.answer import answer_keys, inputs_from_design, report_window

        progress("capture window (drop model)")
        window = report_window(design, fitted_drop_inputs(inputs_from_design(design, values, result, as_built=ab),
                                                          drops_fit), progress=progress)
        prediction = {**pred.to_json_dict(), **answer_keys(window)}
        if drops_fit is not None:
            prediction["drops_fit"] = drops_fit.label_json()
        outputs["prediction.json"] = _json(prediction)
    except NotBistableError as exc:
        notes.append(f"no prediction.json: {exc}")
    progress("report")
    rep = make_report(design, calibration=values, calibration_result=result, fabrication=fab, progress=progress,
                      window=window, as_built=ab, space_grid=space_grid,
                      calibration_svg=outputs.get("calibration.svg"), shop=shop, drops_fit=drops_fit)
    outputs["report.html"] = rep.html.encode()
    outputs["report.json"] = _json(rep.data)
    return outputs, notes


def build(design: Design, outdir: Path, *, protect: tuple[Path, ...] = (), progress=lambda message: None,
          **options) -> tuple[list[Path], list[str]]:
    """Write every output for ``design`` into ``outdir``; returns (written paths, notes).
    ``options`` are those of :func:`build_outputs`. The output targets are checked before any
    work (an input among them, a folder in the way), so a refusal comes at once."""
    atomic.check_targets([Path(outdir) / name for name in output_names(design, formats=options.get("formats", ("dxf", "svg")))],
                         protect=protect, folder=Path(outdir))
    outputs, notes = build_outputs(design, progress=progress, **options)
    progress(f"writing {len(outputs)} files to {outdir}")
    atomic.pause_point("rendered")
    written, publish_notes = atomic.publish_folder(outdir, outputs, protect=protect)
    return written, notes + publish_notes
