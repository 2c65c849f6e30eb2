"""The full build of one design: every output file in one folder (issue 7).

``pattern.fold`` / ``pattern.svg`` (crease pattern), ``<layer>.dxf`` / ``<layer>.svg`` for every
layer with ``manifest.json`` and ``assembly.md`` (cut files), ``calibration.json`` /
``calibration.svg`` (when the design has a ``[calibration]`` section), ``prediction.json`` (when the
design is bistable, so that a drop can trigger it), and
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


def build_outputs(design: Design, *, progress=lambda message: None) -> tuple[dict[str, bytes], list[str]]:
    """(file name -> contents for every output, notes for the user) of :func:`build`."""
    from leaffab.fabrication.cutset import cut_outputs, fabricate
    from leaffab.pattern import pattern_for
    from leaffab.pattern.fold import fold_json
    from leaffab.pattern.svg import crease_pattern_drawing
    from leaffab.prediction.calibrated import design_calibration, from_cal_json
    from leaffab.prediction.threshold import NotBistableError, predict
    from leaffab.report.document import make_report
    from leaffab.writers.svg import render_svg

    notes: list[str] = []
    progress("crease pattern")
    pattern = pattern_for(design)
    title = f"{design.name} crease pattern"
    outputs = {
        "pattern.fold": fold_json(pattern, title=title).encode(),
        "pattern.svg": render_svg(crease_pattern_drawing(pattern, title=title)),
    }
    progress("cut files")
    fab = fabricate(design)
    cut = cut_outputs(design, fab=fab)
    clash = sorted(set(cut) & set(outputs))
    if clash:
        raise AssertionError(f"cut files collide with other outputs: {clash}")
    outputs.update(cut)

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
    try:
        outputs["prediction.json"] = _json(predict(design, values).to_json_dict())
    except NotBistableError as exc:
        notes.append(f"no prediction.json: {exc}")
    progress("report")
    rep = make_report(design, calibration=values, calibration_result=result, fabrication=fab, progress=progress)
    outputs["report.html"] = rep.html.encode()
    outputs["report.json"] = _json(rep.data)
    return outputs, notes


def build(design: Design, outdir: Path, *, protect: tuple[Path, ...] = (), progress=lambda message: None
          ) -> tuple[list[Path], list[str]]:
    """Write every output for ``design`` into ``outdir``; returns (written paths, notes)."""
    outputs, notes = build_outputs(design, progress=progress)
    progress(f"writing {len(outputs)} files to {outdir}")
    atomic.pause_point("rendered")
    written, publish_notes = atomic.publish_folder(outdir, outputs, protect=protect)
    return written, notes + publish_notes
