"""Using a fit: FIT.json read back and its values put into a design (docs/model.md §10).

``window``, ``predict``, ``tune --target-window``, ``build``, ``report``, ``sweep`` and ``design-for`` take ``--drops-fit
FIT.json`` (or the design key ``[dynamics] drops_fit``); every fitted value replaces the design key
it is named by, and the commands label their results as coming from a fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from leaffab.errors import LeaffabError


@dataclass(frozen=True)
class DropsFit:
    """A FIT.json: its file, its fitted values (design key -> value) and the whole document."""

    path: Path
    values: dict
    doc: dict

    def label_json(self) -> dict:
        """What a command's JSON says about the fit it used."""
        return {"file": str(self.path), "label": self.doc.get("label"), "design": self.doc.get("design"),
                "params": {k: {"value": v["value"], "interval": v["interval"], "default": v["default"]}
                           for k, v in self.doc["params"].items()},
                "scatter_mm": self.doc.get("scatter_mm"), "n_drops": self.doc.get("n_drops"),
                "window": self.doc.get("window")}

    def summary(self) -> str:
        vals = ", ".join(f"{k} = {v['value']:.4g} (default {v['default']:.4g})" for k, v in self.doc["params"].items())
        return f"fitted to {self.doc.get('n_drops')} drops ({self.path.name}): {vals}"


MAX_FIT_JSON_BYTES = 16 * 1024 * 1024
"""Largest FIT.json read: it holds the drops (at most ``prediction.drops.MAX_DROPS``, about 100
bytes each) and the simulated table (tens of windows), so a real one is well under 2 MB; the
limit is that of a CAL.json."""


def read_fit(path) -> DropsFit:
    """FIT.json from ``leaffab drops fit -o``; one-line errors naming the file and key."""
    from leaffab.dropfit.params import BY_NAME
    from leaffab.inputfiles import read_json_document

    p = Path(path)
    doc = read_json_document(p, what="drops fit file", kind="drops fit", max_bytes=MAX_FIT_JSON_BYTES)
    if not isinstance(doc, dict) or doc.get("kind") != "leaffab drops fit":
        raise LeaffabError(f"{p}: not a leaffab drops fit (expected the JSON that 'leaffab drops fit -o' writes)")
    params = doc.get("params")
    if not isinstance(params, dict) or not params:
        raise LeaffabError(f"{p}: params: expected an object of fitted inputs")
    values = {}
    for name, entry in params.items():
        if name not in BY_NAME:
            raise LeaffabError(f"{p}: params: {name!r} is not a drop-model input leaffab fits")
        try:
            v = float(entry["value"])
            float(entry["default"])
            lo, hi = (float(x) for x in entry["interval"])
        except (KeyError, TypeError, ValueError, OverflowError):  # OverflowError: an integer beyond the floats
            raise LeaffabError(f"{p}: params.{name}: expected value, default and interval [lo, hi]") from None
        param = BY_NAME[name]
        if not (math.isfinite(v) and param.lo <= v <= param.hi and lo <= v <= hi):
            raise LeaffabError(f"{p}: params.{name}.value {v!r} lies outside its range [{param.lo:g}, {param.hi:g}] "
                               "or its interval")
        values[name] = v
    return DropsFit(p, values, doc)


def fit_for(args, design) -> DropsFit | None:
    """The fit a command uses: ``--drops-fit`` if given, else the design's ``[dynamics] drops_fit``."""
    given = getattr(args, "drops_fit", None)
    if given:
        return read_fit(given)
    path = getattr(design.dynamics, "drops_fit", None)
    if path is None:
        return None
    if not Path(path).is_file():
        raise LeaffabError(f"{design.source or design.name}: [dynamics] drops_fit: {path} does not exist (a relative "
                           "path is taken from the design file's folder)")
    return read_fit(path)


def fitted_design(design, fit: DropsFit | None):
    """``design`` with the fitted values in place of the keys they are named by."""
    from leaffab.dropfit.adapter import apply_overrides

    if fit is None:
        return design
    return apply_overrides(design, fit.values)


MODEL_KEYWORDS = {"ball.restitution": "restitution", "ball.modulus_MPa": "modulus_MPa",
                  "dynamics.plate_friction": "friction", "dynamics.plate_restitution": "plate_restitution"}
"""The drop model's keyword (and band input) of each fitted design key other than the loss factor."""


def fitted_drop_inputs(inputs, fit: DropsFit | None):
    """The drop inputs a command resolved (:class:`~leaffab.dynamics.answer.DropInputs`) with the
    fit's: a fitted loss factor replaces the calibration's (with the fit's interval as its range in
    the band), and every other fitted input's band range becomes its fitted interval."""
    from dataclasses import replace

    if fit is None:
        return inputs
    kw = {}
    params = fit.doc["params"]
    if "dynamics.loss_factor" in fit.values:
        lo, hi = params["dynamics.loss_factor"]["interval"]
        kw.update(loss_factor=fit.values["dynamics.loss_factor"], loss_source=f"fitted to drops ({fit.path.name})",
                  loss_range=(float(lo), float(hi)))
    ranges = tuple(sorted((MODEL_KEYWORDS[name], (float(params[name]["interval"][0]), float(params[name]["interval"][1])))
                          for name in fit.values if name in MODEL_KEYWORDS))
    if ranges:
        kw["fitted_ranges"] = ranges
    return replace(inputs, **kw)


def other_ball_note(fit: DropsFit | None, mass_g: float, radius_mm: float) -> str | None:
    """Why the fit's ball values may not describe a ball of ``mass_g`` and ``radius_mm``, or None:
    the fit fitted a ``ball.`` key and none of the balls its windows were simulated for (the
    drops' balls, ``window`` and ``windows_by_ball`` of FIT.json) is that one."""
    if fit is None:
        return None
    fitted = sorted(k for k in fit.values if k.startswith("ball."))
    if not fitted:
        return None
    windows = [fit.doc.get("window") or {}] + list(fit.doc.get("windows_by_ball") or [])
    balls = {(w.get("ball_mass_g"), w.get("ball_radius_mm")) for w in windows}
    if any(m is not None and r is not None and math.isclose(m, mass_g, rel_tol=1e-9)
           and math.isclose(r, radius_mm, rel_tol=1e-9) for m, r in balls):
        return None
    seen = ", ".join(f"{m:g} g, radius {r:g} mm" for m, r in sorted(b for b in balls if None not in b)) or "unknown"
    return (f"{', '.join(fitted)} of {fit.path.name} were fitted to drops of another ball ({seen}) than this "
            f"{mass_g:g} g object of radius {radius_mm:g} mm: they describe that ball's contact, and are used for "
            "this object only as the best values at hand")


def fitted_loss(fit: DropsFit | None, loss_factor, loss_source):
    """The loss factor and its source: the fit's when it fitted ``dynamics.loss_factor`` (it then
    overrides the calibration's), else those given."""
    if fit is not None and "dynamics.loss_factor" in fit.values:
        return fit.values["dynamics.loss_factor"], f"fitted to drops ({fit.path.name})"
    return loss_factor, loss_source
