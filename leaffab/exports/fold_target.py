"""The folded state a crease-pattern FOLD file asks its reader to fold to.

Origami Simulator folds every crease towards its ``edges_foldAngle`` (at 100 % "fold percent"), so
the flat pattern carries the fold angles of one uniform state (docs/model.md §4): the
design's closed or open stable state, located by :func:`leaffab.asbuilt.landscape` (the
one definition of the minima in leaffab), or ``full``, the end of the closed branch
(psi = pi/2 - alpha, the main creases folded shut).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from leaffab.errors import LeaffabError

FOLD_TO = ("closed", "open", "full")


class NoStableStateError(LeaffabError):
    """The design's energy has no minimum in the phase asked for."""


@dataclass(frozen=True)
class FoldTarget:
    """One uniform state: its name (a :data:`FOLD_TO` entry), Euler angle and a sentence saying
    where it comes from."""

    name: str
    psi_rad: float
    description: str

    @property
    def psi_deg(self) -> float:
        return math.degrees(self.psi_rad)


def fold_target(design, which: str = "closed", *, as_built=None) -> FoldTarget:
    """The uniform state ``which`` of ``design`` (its laminate as cut: ``as_built``, default
    :func:`leaffab.asbuilt.solve` of ``design``).

    Raises :class:`NoStableStateError` (a :class:`LeaffabError`) naming ``--fold-to`` when the design
    has no stable state in that phase (a monostable design).
    """
    from leaffab.kinematics.uniform import branch_limits

    if which not in FOLD_TO:
        raise LeaffabError(f"--fold-to {which}: expected one of {', '.join(FOLD_TO)}")
    if which == "full":
        psi = branch_limits(design.pattern.alpha_rad)[1]
        return FoldTarget("full", psi, f"full: the end of the closed branch (psi = {math.degrees(psi):.4f} deg, "
                          "main creases folded shut)")
    from leaffab.asbuilt import landscape

    ls = landscape(design, as_built=as_built)
    m = ls.closed_min if which == "closed" else ls.open_min
    if m is None:
        raise NoStableStateError(f"--fold-to {which}: the design has no {which} stable state (its energy has no "
                                 f"minimum with psi {'>' if which == 'closed' else '<'} 0); choose another --fold-to")
    return FoldTarget(which, m.psi_rad, f"the {which} stable state of the energy landscape "
                      f"(psi = {m.psi_deg:.4f} deg)")


def target_fold_angles_rad(pattern, psi_rad: float):
    """Fold angle of every edge of ``pattern`` at Euler angle ``psi_rad`` on the uniform path
    (radians; 0 on the border)."""
    import numpy as np

    from leaffab.kinematics.folded import edge_fold_angles
    from leaffab.kinematics.uniform import rho_boundary, rho_main

    n = pattern.n_cell
    rm = np.full(n, float(rho_main(psi_rad, pattern.alpha_rad)))
    rb = np.full(n, float(rho_boundary(psi_rad)))
    return edge_fold_angles(pattern, rm, rb)


def target_fold_json(pattern, target: FoldTarget, *, title: str) -> str:
    """The flat pattern as FOLD JSON whose ``edges_foldAngle`` fold it to ``target``; the state is
    named in ``frame_description`` and ``leaffab:fold_to``."""
    from leaffab.pattern.fold import fold_json

    return fold_json(
        pattern, title=title, fold_angles_rad=target_fold_angles_rad(pattern, target.psi_rad),
        fold_to={"state": target.name, "psi_deg": round(target.psi_deg, 9) + 0.0},
        description=f"edges_foldAngle folds this pattern to {target.description}",
    )


def chosen_fold_target(design, which: str | None, *, as_built=None) -> tuple[FoldTarget, str | None]:
    """(target, note): ``which`` as :func:`fold_target`; ``None`` means the closed stable state, or
    ``full`` with a note saying so when the design has none."""
    if which is not None:
        return fold_target(design, which, as_built=as_built), None
    try:
        return fold_target(design, "closed", as_built=as_built), None
    except NoStableStateError:
        return (fold_target(design, "full", as_built=as_built),
                "the design has no closed stable state: pattern.fold folds to the end of the closed branch")
