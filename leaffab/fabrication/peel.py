"""Do the PET strips' own bonds hold? (docs/model.md §8)

A PET strip bent by its crease away from its rest angle carries the spring moment
``M = k |rho - rest|`` (docs/model.md §5; ``k = kappa_per_width * w_eff`` for the perforated
strip, §6) across its crease band into the adhesive on each side. Taken at the crease's largest
departure from rest anywhere on the designed path between the stable states (the fold margin
added, as for the thickness rule), the moment tries to peel each bond piece off from its edge at
the band. A piece of width ``a`` across the crease and length ``l`` along it resists, pivoting about
its far edge, a moment of about ``P l a = P A``: the peel strength ``P`` (N per mm of peel front,
the 90 deg peel value of a tape's data sheet) times the piece's area ``A``. This lever estimate is
the conservative one for bonds as narrow as these (a wide bond fails by a peel front running in
from the edge, which the energy release rate ``M^2 / (2 D l^2)`` of the bent PET governs instead).
The margin ``P A / M`` must exceed 1.

A margin below 1 is a warning, not a refusal: the default peel strength is a GUESS (no data-sheet
90 deg peel value of the PET's adhesive was found), and with it the check gives the paper's own
prototype a margin below 1 (0.93) although that prototype held through the paper's tests (its
creases cycled 100 times, its drop tests). What the check asks of the user is a coupon test of the
bond (docs/model.md §8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from leaffab.design.model import PetSpec

DEFAULT_PEEL_N_PER_MM = next(f.default for f in fields(PetSpec) if f.name == "bond_peel_N_per_mm")
"""``[pet] bond_peel_N_per_mm``'s default: a GUESS, no data-sheet value found (docs/model.md §8)."""


@dataclass(frozen=True)
class BondCheck:
    """The bond of the PET strip on ``crease``: the moment it must carry (N mm) at the fold angle
    ``angle_deg`` (the largest departure from the rest angle ``rest_deg``), the smaller of its two
    bond pieces (mm^2), the peel strength used (N/mm) and the moment that piece holds (N mm)."""

    crease: str
    moment_Nmm: float
    angle_deg: float
    rest_deg: float
    bond_area_mm2: float
    peel_N_per_mm: float
    capacity_Nmm: float

    @property
    def margin(self) -> float:
        return self.capacity_Nmm / self.moment_Nmm if self.moment_Nmm > 0 else math.inf

    @property
    def holds(self) -> bool:
        return self.margin >= 1.0


def bond_checks(fab) -> tuple[BondCheck, ...]:
    """One :class:`BondCheck` per PET strip of a fabrication, in crease order, with the springs of
    the laminate as cut that the fabrication carries (:func:`leaffab.asbuilt.fabricate`)."""
    from leaffab.fabrication.collision import pet_adhesive_names

    glue_names = pet_adhesive_names(fab.stack)
    glue = next((lc for lc in fab.nominal if lc.layer.name in glue_names), None)
    springs = fab.springs
    if springs is None and fab.strips:
        raise ValueError("the PET bond check needs the crease springs: fabricate the design with "
                         "leaffab.asbuilt.fabricate, or pass springs= to leaf_layers")
    peel = fab.design.pet.bond_peel_N_per_mm
    out = []
    for st in fab.strips:
        c, label = st.frame.crease, st.frame.label
        if glue is not None:
            areas = [p.area for p, n in zip(glue.pieces, glue.names) if n.startswith(f"adhesive of the PET strip on {label},")]
        else:
            areas = [b.area for b in st.bonds]
        if not areas:
            continue
        k, rest = float(springs.k_Nmm_per_rad[c]), float(springs.rest_rad[c])
        v, m = fab.plan.range_rad(c)
        angle = max((v, -m), key=lambda a: abs(a - rest))
        moment = k * abs(angle - rest)
        area = min(areas)
        out.append(BondCheck(label, moment, math.degrees(angle), math.degrees(rest), area, peel, peel * area))
    return tuple(out)


def peel_is_the_guess(peel_N_per_mm: float) -> bool:
    """Whether a design's peel strength is the default GUESS rather than a value the user entered."""
    return math.isclose(peel_N_per_mm, DEFAULT_PEEL_N_PER_MM)


def weak_bond_advice(peel_N_per_mm: float) -> str:
    """What a margin below 1 means, in the words the note on stderr and assembly.md share
    (docs/model.md §8): with the GUESS peel strength the paper's prototype fails the check too, yet it
    held; so the user tests a coupon's bond instead of the build being refused."""
    if peel_is_the_guess(peel_N_per_mm):
        src = (f"[pet] bond_peel_N_per_mm = {peel_N_per_mm:g} N/mm is a GUESS (no data-sheet peel value was "
               "found for the PET's adhesive), and with it the paper's prototype (templates/paper-prototype.toml) "
               "gets a margin below 1 too, yet it held through the paper's tests; so")
    else:
        src = f"[pet] bond_peel_N_per_mm = {peel_N_per_mm:g} N/mm is your value;"
    return (f"{src} a margin below 1 is a warning to test a coupon (leaffab coupon: fold its PET crease "
            "through the leaf's range and see that the strip stays bonded), not a refusal")
