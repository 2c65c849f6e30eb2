"""The PET spring a design itself states, as calibration values (no uncertainty)."""

from __future__ import annotations

from leaffab.design import Design
from leaffab.errors import LeaffabError
from leaffab.prediction.calibrated import SECTION_OF_ROLE, CalibrationValues


def design_pet_values(design: Design) -> CalibrationValues:
    """Stiffness per width and rest-angle magnitude of the design's PET creases.

    Tuning and the E_Gap map vary the PET spring; that needs ``kappa_per_width`` on the PET crease
    sections, since a per-crease ``kappa`` does not change with the perforation.
    """
    where = str(design.source) if design.source is not None else design.name
    if not design.pet.creases:
        raise LeaffabError(f"{where}: [pet] creases is empty: no PET crease to tune or sweep")
    specs = {SECTION_OF_ROLE[r]: design.creases[SECTION_OF_ROLE[r]] for r in design.pet.creases}
    for section, spec in specs.items():
        if spec.kappa_per_width is None:
            raise LeaffabError(
                f"{where}: [creases.{section}] gives kappa per crease, but it carries PET: give kappa_per_width "
                "(N*mm/rad/mm) so the perforation sets the stiffness"
            )
    first = specs[SECTION_OF_ROLE[design.pet.creases[0]]]
    return CalibrationValues(first.kappa_per_width, 0.0, abs(first.rest_angle_deg or 0.0), 0.0, source="design")
