"""How each layer is cut and laid (docs/model.md §8): which laser layers run on the loose sheet
and which on the stack, how deep each cuts, which face is up, whether the file is mirrored, and
which liner stays.

The kinds of sheet, from the stack's roles:

- the bottom paper (the first layer) is cut through as a loose sheet and stays on the board: the
  stack is built on it;
- the hinge and every other paper get their registration holes as loose sheets and are cut on the
  stack;
- an adhesive that keeps liner strips (directly under a paper above the hinge) is a double-liner
  film, cut with its top liner up and laid as cut: a kiss cut (``KISS``: top liner and adhesive, the
  bottom liner whole) parts the adhesive along the edges of the crease bands, a liner cut
  (``LINER``) the top liner round the strips;
- every other adhesive is a transfer tape on one liner: cut adhesive up, liner down, the pieces
  kiss cut (``KISS``, the liner whole), weeded, then turned over onto the pins and pressed; its file
  is mirrored so that, turned over, its holes fit the pins;
- the stiffener is cut through, its strips held in the sheet by tabs.
"""

from __future__ import annotations

from dataclasses import dataclass

from leaffab.fabrication.adhesive import liner_layers

THROUGH, KISS, LINER, ENGRAVE = "through", "kiss", "liner", "engrave"


@dataclass(frozen=True)
class LayerProcess:
    """One layer's way through the shop.

    ``sheet`` names the kind of sheet (``panel_loose``, ``panel_stack``, ``hinge``, ``liner_film``,
    ``transfer_tape``, ``stiffener``); ``loose`` and ``stack`` are the laser layers run on the loose
    sheet and on the stack, in order (``TEST`` before ``CUT``); ``kinds`` gives each laser layer's cut
    depth (docs/model.md §8); ``carrier`` is true when the layer is a small patch taped onto a
    carrier card over the card's window (``WINDOW``): the card is cut first, the patch is taped on
    it where ``ENGRAVE`` marks, and the patch is cut without moving the card; the card then goes on
    the stack turned over, patch down, so such a layer's file is mirrored."""

    name: str
    role: str
    sheet: str
    loose: tuple[str, ...]
    stack: tuple[str, ...]
    kinds: dict
    mirrored: bool
    face_up: str
    liner: str
    carrier: bool = False

    @property
    def laser_layers(self) -> tuple[str, ...]:
        order = ("REGISTRATION", "ENGRAVE", "WINDOW", "TEST", "KISS", "CUT", "LINER", "FRAME")
        used = set(self.loose) | set(self.stack)
        return tuple(n for n in order if n in used)


def _kinds(**extra) -> dict:
    return {"REGISTRATION": THROUGH, "ENGRAVE": ENGRAVE, "FRAME": THROUGH, "WINDOW": THROUGH, **extra}


def layer_processes(stack, *, carriers=frozenset()) -> dict:
    """Layer name -> :class:`LayerProcess` for the stack (bottom to top); ``carriers`` names the
    loose layers cut from a patch in a carrier's window."""
    liners = liner_layers(stack)
    hinge = next(s for s in stack if s.role == "hinge")
    out = {}
    for s in stack:
        n = s.name
        small = n in carriers
        if s.role == "panel" and s.index == 0 and s.index < hinge.index:
            out[n] = LayerProcess(n, s.role, "panel_loose", ("REGISTRATION", "ENGRAVE", "CUT", "FRAME"), (),
                                  _kinds(CUT=THROUGH), False, "either face up", "no liner")
        elif s.role == "panel":
            out[n] = LayerProcess(n, s.role, "panel_stack", ("REGISTRATION", "ENGRAVE", "FRAME"), ("TEST", "CUT"),
                                  _kinds(CUT=THROUGH, TEST=THROUGH), False, "either face up", "no liner")
        elif s.role == "hinge":
            out[n] = LayerProcess(n, s.role, "hinge", ("REGISTRATION", "ENGRAVE", "FRAME"), ("TEST", "CUT"),
                                  _kinds(CUT=THROUGH, TEST=THROUGH), False, "either face up", "no liner")
        elif s.role == "adhesive" and n in liners:
            out[n] = LayerProcess(n, s.role, "liner_film", ("REGISTRATION", "ENGRAVE", "KISS", "LINER", "FRAME"), (),
                                  _kinds(KISS=KISS, LINER=LINER), False,
                                  "top liner up (the face the paper above goes on)",
                                  "the bottom liner stays whole through the cut and comes off just before the sheet "
                                  "goes on the pins; the top liner stays on the strips until the paper above is cut")
        elif s.role == "adhesive":
            loose = (("REGISTRATION", "ENGRAVE", "WINDOW", "KISS", "FRAME") if small
                     else ("REGISTRATION", "ENGRAVE", "KISS", "FRAME"))
            out[n] = LayerProcess(n, s.role, "transfer_tape", loose, (), _kinds(KISS=KISS), True,
                                  "adhesive up, liner down", "the liner stays whole and carries the pieces until they "
                                  "are pressed on", carrier=small)
        else:
            # a patch on a carrier card goes on the stack card up, patch down: the file is mirrored
            loose = (("REGISTRATION", "ENGRAVE", "WINDOW", "CUT", "FRAME") if small
                     else ("REGISTRATION", "ENGRAVE", "CUT", "FRAME"))
            out[n] = LayerProcess(n, s.role, "stiffener", loose, (), _kinds(CUT=THROUGH), small,
                                  "either face up" + (" (a patch on its carrier card)" if small else ""), "no liner",
                                  carrier=small)
    return out
