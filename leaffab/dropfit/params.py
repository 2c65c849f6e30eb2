"""The drop-model inputs a fit may choose, each named by the design key it stands for, with the
plausible range the fit searches (docs/model.md §10).

The range bounds the fit and the tabulation of the window ends; its source is stated. An input
whose value is only known to lie in a range is exactly what drops can pin.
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


PARAMS: tuple[Param, ...] = (
    Param("ball.restitution", "", 0.0, 0.95,
          "physical bounds of a coefficient of restitution; 1 is left out because a perfectly elastic ball never "
          "comes to rest in the model, so no outcome is ever decided"),
    Param("dynamics.loss_factor", "", 0.0, 0.6,
          "GUESS: from a loss-free crease to about twice the 0.28 of the bundled synthetic cyclic test (thin PET "
          "films are quoted at a few per cent)"),
)
"""Every input ``drops fit --param`` accepts, in the order the default choice lists them."""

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
