"""The drop-model inputs a fit may choose, each named by the design key it stands for, with the
plausible range the fit searches (docs/model.md §10): the drop model's own stated range and source
(docs/model.md §9).

The range bounds the fit and the tabulation of the window ends. An input whose value is only known
to lie in a range is exactly what drops can pin.
"""

from __future__ import annotations

from dataclasses import dataclass

from leaffab.errors import LeaffabError


@dataclass(frozen=True)
class Param:
    """A fittable input: its design key, unit, plausible range [lo, hi] and where the range comes from."""

    name: str
    unit: str
    lo: float
    hi: float
    range_source: str

    @property
    def width(self) -> float:
        return self.hi - self.lo

    def clip(self, v: float) -> float:
        return min(max(float(v), self.lo), self.hi)


def _from_defaults() -> tuple[Param, ...]:
    """The drop model's own stated ranges (leaffab/dynamics/defaults.py, docs/model.md §9)."""
    from leaffab.dynamics import defaults as D

    def p(name, inp):
        return Param(name, inp.unit, float(inp.low), float(inp.high), ("GUESS: " if inp.guess else "") + inp.source)

    return (p("ball.restitution", D.BALL_RESTITUTION), p("dynamics.loss_factor", D.LOSS_FACTOR_GUESS),
            p("ball.modulus_MPa", D.BALL_MODULUS), p("dynamics.plate_friction", D.PLATE_FRICTION),
            p("dynamics.plate_restitution", D.PLATE_RESTITUTION))


PARAMS: tuple[Param, ...] = _from_defaults()
"""Every input ``drops fit --param`` accepts, in the order the default choice lists them: the drop
model's inputs that only a drop can pin and whose design key holds one value (the layer densities
are per layer, and the restitution speeds are the definitions of the restitutions, not unknowns)."""

BY_NAME = {p.name: p for p in PARAMS}


def lookup(names) -> tuple[Param, ...]:
    """The parameters named (each once, in the order given); one-line error for an unknown name."""
    out = []
    for name in names:
        if name not in BY_NAME:
            raise LeaffabError(f"--param {name}: not a drop-model input a fit can choose; one of "
                               f"{', '.join(BY_NAME)}")
        if BY_NAME[name] in out:
            raise LeaffabError(f"--param {name}: named twice")
        out.append(BY_NAME[name])
    if len(out) > 3:
        raise LeaffabError("--param: at most 3 inputs at once (the window ends are tabulated over a grid of "
                           "all of them)")
    return tuple(out)
