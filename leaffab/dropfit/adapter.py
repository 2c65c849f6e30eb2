"""The one place that knows how the drop model is built and how its window is searched
(docs/model.md §9): given a design, its calibration, a ball and values for some design keys, the
window ends h_trigger and h_escape. Everything else in :mod:`leaffab.dropfit` sees only this.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields, is_dataclass, replace

from leaffab.errors import LeaffabError


@dataclass(frozen=True)
class Ball:
    """The dropped ball of a set of drops."""

    mass_g: float
    radius_mm: float

    def label(self) -> str:
        return f"{self.mass_g:g} g, radius {self.radius_mm:g} mm"


@dataclass(frozen=True)
class Ends:
    """Both ends of the capture window (m); None: none found (no trigger up to the model's largest
    height, no escape up to ``escape_limit_m``)."""

    h_trigger_m: float | None
    h_escape_m: float | None
    escape_limit_m: float


@dataclass(frozen=True)
class ModelInputs:
    """What the drop model is built from besides the fitted keys: the design, the calibration
    values applied to its PET creases (or None) and the crease loss factor the calibration fitted
    (None: the design's, else the model's default) with its source; ``resolved``: the
    :class:`~leaffab.dynamics.answer.DropInputs` a command resolved them into (None: made here)."""

    design: object
    calibration: object = None
    loss_factor: float | None = None
    loss_source: str | None = None
    calibration_synthetic: bool = False
    resolved: object = None

    @classmethod
    def from_drop_inputs(cls, design, resolved) -> "ModelInputs":
        """The inputs ``window`` resolved (:func:`leaffab.dynamics.answer.inputs_from_args`),
        without the laminate as cut (solved again once per process: it is large to send)."""
        slim = replace(resolved, as_built=None)
        return cls(design, slim.calibration, slim.loss_factor, slim.loss_source, slim.synthetic, slim)


FITTED_LOSS_SOURCE = "fitted to drops"

MODEL_ATTRIBUTES = {"ball.restitution": "restitution", "ball.modulus_MPa": "modulus_MPa",
                    "dynamics.plate_friction": "friction", "dynamics.plate_restitution": "plate_restitution",
                    "dynamics.loss_factor": "loss_factor"}
"""The attribute of a built drop model that holds the value it uses for each fittable design key."""


def design_ball(design) -> Ball:
    return Ball(float(design.ball.mass_g), float(design.ball.radius_mm))


def apply_overrides(design, values: dict[str, float]):
    """``design`` with each ``section.key`` of ``values`` set (``[ball] restitution``, ``[dynamics]
    loss_factor``, ...); a key that names no field of a simple section is an error."""
    for name, v in sorted(values.items()):
        section, _, key = name.rpartition(".")
        spec = getattr(design, section, None) if section and "." not in section else None
        if spec is None or not is_dataclass(spec) or key not in {f.name for f in fields(spec)}:
            raise LeaffabError(f"{name}: not a key of the design's drop-model sections")
        design = replace(design, **{section: replace(spec, **{key: float(v)})})
    return design


@functools.lru_cache(maxsize=8)
def _geometry_cache(design) -> dict:
    """One cache of the leaf's geometry tables per design (the drop model keys it by ball radius):
    the fitted keys change no geometry, so every model of a fit shares it."""
    return {}


@functools.lru_cache(maxsize=8)
def _as_built(design):
    """The design's laminate as cut, solved once (:func:`leaffab.asbuilt.solve`): the fitted keys
    (ball, plate, losses) change nothing of the laminate."""
    from leaffab.asbuilt import solve

    return solve(design)


def drop_inputs_for(inputs: ModelInputs, ball: Ball, values: dict[str, float] | None = None):
    """The :class:`~leaffab.dynamics.answer.DropInputs` of ``ball`` with ``values`` in place: those
    the command resolved (the calibration and its loss factor), with a fitted
    ``dynamics.loss_factor`` in place of the calibration's and the design's laminate as cut solved
    once per design."""
    from leaffab.dynamics.answer import drop_inputs

    values = values or {}
    base = inputs.resolved
    if base is None:
        base = drop_inputs(inputs.design, inputs.calibration, None, synthetic=inputs.calibration_synthetic)
        base = replace(base, loss_factor=inputs.loss_factor, loss_source=inputs.loss_source)
    kw = {"ball_mass_g": ball.mass_g, "as_built": _as_built(inputs.design)}
    if "dynamics.loss_factor" in values:
        kw.update(loss_factor=float(values["dynamics.loss_factor"]), loss_source=FITTED_LOSS_SOURCE)
    return replace(base, **kw)


def model_for(inputs: ModelInputs, ball: Ball, values: dict[str, float] | None = None):
    """The drop model of ``ball`` with ``values`` (design key -> value) in place of the design's,
    built by :func:`leaffab.dynamics.answer.build_model` exactly as ``window`` builds it (loading
    along the fitted branch, the compliant ball, the plate with friction: docs/model.md §9)."""
    from leaffab.dynamics.answer import build_model

    values = dict(values or {})
    design = apply_overrides(inputs.design, values)
    design = replace(design, ball=replace(design.ball, mass_g=ball.mass_g, radius_mm=ball.radius_mm))
    return build_model(design, drop_inputs_for(inputs, ball, values), cache=_geometry_cache(inputs.design))


def current_values(inputs: ModelInputs, ball: Ball, names) -> dict[str, float]:
    """The value the model uses now for each design key in ``names`` (its default for the fit)."""
    model = model_for(inputs, ball)
    out = {}
    for name in names:
        if name in MODEL_ATTRIBUTES:
            out[name] = float(getattr(model, MODEL_ATTRIBUTES[name]))
        else:
            section, _, key = name.rpartition(".")
            out[name] = float(getattr(getattr(inputs.design, section), key))
    return out


def window_ends(inputs: ModelInputs, ball: Ball, values: dict[str, float] | None = None) -> Ends:
    """The capture window of ``ball`` on the design with ``values`` (design key -> value) applied."""
    from leaffab.dynamics.window import capture_window

    w = capture_window(model_for(inputs, ball, values))
    return Ends(w.h_trigger_m, w.h_escape_m, w.escape_limit_m)


def check_balls(inputs: ModelInputs, balls, names) -> None:
    """Refuse, before any simulation, a ball the drop model's Hertz contact cannot describe at a ball
    modulus the run may simulate (the design's, and the low end of its range when
    ``ball.modulus_MPa`` is among ``names``): the model's own bound, a static overlap of at most
    :data:`leaffab.dynamics.model.MAX_STATIC_OVERLAP` of the radius (docs/model.md §9).

    ``balls``: (:class:`Ball`, where it came from: the drops file's line and columns, a flag, the
    design's keys), so that the one-line error names what the user wrote, not the model's keyword."""
    from leaffab.dropfit.params import BY_NAME
    from leaffab.dynamics import contact
    from leaffab.dynamics.model import MAX_STATIC_OVERLAP, static_overlap_m

    design = inputs.design
    moduli = [float(design.ball.modulus_MPa)]
    if "ball.modulus_MPa" in names:
        moduli.append(BY_NAME["ball.modulus_MPa"].lo)
    E_MPa = min(moduli)
    E_star = contact.effective_modulus_Pa(E_MPa * 1e6, design.ball.poisson_ratio)
    for ball, origin in balls:
        radius_m = ball.radius_mm / 1000.0
        delta = static_overlap_m(ball.mass_g / 1000.0, radius_m, E_star)
        if delta > MAX_STATIC_OVERLAP * radius_m:
            raise LeaffabError(
                f"{origin}: a {ball.label()} ball would sink {delta * 1000:.3g} mm ({100 * delta / radius_m:.0f} % of "
                f"its radius) into a flat under its own weight at ball modulus {E_MPa:g} MPa, more than the "
                f"{100 * MAX_STATIC_OVERLAP:.0f} % the drop model's Hertz contact describes (docs/model.md §9)")
