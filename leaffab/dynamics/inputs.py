"""The inputs of ``drop`` and ``window`` as the CLI resolves them: the calibration exactly as
``predict`` resolves it (leaffab.commands.common), and the crease loss factor from that same
calibration (CAL.json ``loss_factor``, or the fit of the CSV) when it has one."""

from __future__ import annotations

from pathlib import Path


def calibration_and_loss(args, design):
    """(calibration values or None, loss factor or None, where the loss factor comes from)."""
    from leaffab.commands import common

    values, result = common.calibration_inputs(args, design)
    if values is None:
        return None, None, None
    if result is not None:
        loss = getattr(result, "loss", None)
        return values, (None if loss is None else loss.value), f"fitted by calibrate ({result.source_file})"
    from leaffab.errors import LeaffabError
    from leaffab.prediction.calibrated import read_cal_json

    path = Path(args.calibration)
    loss = read_cal_json(path).get("loss_factor")
    if loss is None:
        return values, None, None
    try:
        eta = float(loss["value"])
    except (KeyError, TypeError, ValueError, OverflowError):
        raise LeaffabError(f"{path}: loss_factor: expected {{\"value\": a number in [0, 1)}}") from None
    if not 0 <= eta < 1:  # nan fails too
        raise LeaffabError(f"{path}: loss_factor value: must be in [0, 1), got {eta!r}")
    return values, eta, f"CAL.json loss_factor ({path.name})"


def build_model(args, design, **kw):
    """The drop model for the CLI arguments (calibration, loss factor, ball mass, offset)."""
    from leaffab.dynamics.model import drop_model

    cal, eta, src = calibration_and_loss(args, design)
    return drop_model(design, cal, ball_mass_g=getattr(args, "ball_mass", None), loss_factor=eta, loss_source=src,
                      offset_mm=getattr(args, "offset_mm", 0.0) or 0.0, **kw), cal, eta, src
