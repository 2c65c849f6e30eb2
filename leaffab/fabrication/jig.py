"""The pin jig (docs/model.md §8): a base board taped to the bed, its three registration holes
cut by the laser itself, and three removable dowel pins that slide into them.

The pins must stand higher than everything laid on them (the whole stack, and a small layer's
carrier card on top of it), or the last sheets would not register; and lower than the laser head
over the lowest sheet cut while they are in (the stack at its first cut: every loose sheet is cut
with the pins out), or the head would strike them. Both are checked against ``[fabrication]``
``pin_height_mm`` and ``head_clearance_mm``.
"""

from __future__ import annotations

from dataclasses import dataclass

from leaffab.errors import LeaffabError

ENGAGE_MM = 0.5
"""How far a pin must stand above the top sheet on it for that sheet to stay on it."""


def pin_notes(check) -> list[str]:
    """What to tell the user about the pins: too short to hold the top sheets (a note, since other
    pins are easily had; pins the head would strike are refused by :func:`pin_check`)."""
    if check.pin_height_mm >= check.top_mm + ENGAGE_MM:
        return []
    return [f"[fabrication] pin_height_mm {check.pin_height_mm:g}: the pins must stand at least {ENGAGE_MM:g} mm above "
            f"the top of what is laid on them ({check.top_mm:.3f} mm above the board), or the last sheets will not "
            f"register: use pins standing {check.top_mm + ENGAGE_MM:.2f} to {check.lowest_cut_mm + check.head_clearance_mm:.2f} "
            "mm above the board"]


@dataclass(frozen=True)
class PinCheck:
    """Heights above the base board (mm): the highest sheet on the pins, the lowest sheet cut
    with the pins in (and which), the pins and the head clearance."""

    top_mm: float
    lowest_cut_mm: float
    lowest_cut: str
    pin_height_mm: float
    head_clearance_mm: float

    @property
    def head_gap_mm(self) -> float:
        """Room between a pin's top and the head over the lowest sheet cut with the pins in."""
        return self.lowest_cut_mm + self.head_clearance_mm - self.pin_height_mm


def pin_check(plan) -> PinCheck:
    """Check the pins of the shop plan's jig; raises :class:`LeaffabError` naming the key when the
    head would strike them (see :func:`pin_notes` for pins too short)."""
    fab = plan.fab
    stack = fab.stack
    card = next(s.spec.thickness_mm for s in stack if s.role == "panel")
    total = sum(s.spec.thickness_mm for s in stack)
    carried = [s for s in plan.sheets if s.process.carrier and not s.empty]
    return head_check(fab.design.fabrication, stack, top_mm=total + (card if carried else 0.0))


def head_check(fabrication, stack, *, top_mm: float = 0.0) -> PinCheck:
    """The part of :func:`pin_check` that can refuse: it depends on the stack and the
    ``[fabrication]`` pins and head alone, not on the part's size (``top_mm``, for the notes only,
    is the highest sheet on the pins)."""
    f = fabrication
    # the first cut on the stack runs on the paper above the hinge, or on the hinge itself
    first = next((s for s in stack if s.role == "panel" and s.index > next(x.index for x in stack if x.role == "hinge")),
                 next(s for s in stack if s.role == "hinge"))
    lowest = sum(s.spec.thickness_mm for s in stack[:first.index + 1])
    what = f"the stack at its first cut, on {first.name}"
    check = PinCheck(top_mm, lowest, what, f.pin_height_mm, f.head_clearance_mm)
    if check.head_gap_mm <= 0:
        raise LeaffabError(
            f"[fabrication] pin_height_mm {f.pin_height_mm:g}: the laser head would strike the pins: head_clearance_mm "
            f"{f.head_clearance_mm:g} over {what} ({lowest:.3f} mm above the board) reaches only "
            f"{lowest + f.head_clearance_mm:.3f} mm; use shorter pins or pull them before that cut")
    return check
