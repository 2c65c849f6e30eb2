"""The last steps of every cut layer, shared by the leaf (:mod:`.cutset`) and the calibration
coupons (:mod:`.coupon`) so the two cannot drift apart: tidy the outlines (:mod:`.hygiene`), then
compensate the kerf and refuse what the kerf would erase (docs/model.md §8)."""

from __future__ import annotations

from dataclasses import replace

from shapely.geometry import Polygon

from leaffab.errors import LeaffabError
from leaffab.fabrication.carrier import snip_lines
from leaffab.fabrication.hygiene import MIN_EDGE_MM, clean_polygon
from leaffab.fabrication.kerf import check_pieces, offset_polygon, shorten_line, snap


def finish_layers(nominal, *, kerf_mm: float, between=lambda layer_cut: None,
                  checks_only: bool = False) -> tuple[tuple, tuple]:
    """(tidied layers, kerf-compensated layers) of the ``LayerCut`` sequence ``nominal``.

    ``between(layer_cut)`` gives, for a layer whose pieces are named per panel, a function naming
    the crease between pieces i and j (for the kerf error), or None. In the compensated layers
    ``tabs`` holds each PET strip's tab snip lines. With ``checks_only`` the same refusals are
    made (every check runs on the same tidied pieces and grown waste) but nothing is compensated
    that no check reads (pieces, liner, perforation lines, snip lines): (tidied layers, ()).
    """
    h = kerf_mm / 2
    barb = max(kerf_mm, MIN_EDGE_MM)

    def tidy(p, neighbours=(), *, snapped=False):
        return snap(clean_polygon(p if snapped else snap(p), barb_mm=barb, neighbours=neighbours))

    def tidy_pieces(polys):
        # each piece keeps the barb width from the others as they are written (those before it
        # already tidied), so a folded corner never closes a gap the kerf rule allows
        raw = [snap(p) for p in polys]
        done = []
        for i in range(len(raw)):
            done.append(tidy(raw[i], done + raw[i + 1:], snapped=True))  # on the grid already
        return tuple(done)

    def tidy_parts(polys):
        # waste and liner pieces may be split where the 1 nm grid closes a hair-thin neck: each part
        # is then cut on its own
        out = []
        for p in polys:
            t = tidy(p)
            out += [q for q in getattr(t, "geoms", [t]) if q.area > 0]
        return tuple(out)

    def grown(polys, by_mm):
        return tuple(clean_polygon(offset_polygon(p, by_mm), barb_mm=0.0) for p in polys)

    tidied = tuple(replace(lc, pieces=tidy_pieces(lc.pieces), liner=() if checks_only else tidy_parts(lc.liner),
                           waste=tidy_parts(lc.waste))
                   for lc in nominal)
    compensated = []
    for lc in tidied:
        # check_pieces reads the compensated pieces only to see whether the layer has any
        pieces = lc.pieces if checks_only else grown(lc.pieces, h)
        check_pieces(kerf_mm, lc.layer.name, lc.names, lc.pieces, pieces, between=between(lc))
        waste = grown(lc.waste, -h)
        if any(w.is_empty or not isinstance(w, Polygon) for w in waste):
            raise LeaffabError(f"[fabrication] kerf_mm {kerf_mm:g}: on layer {lc.layer.name} the slot around a strip "
                               "is narrower than the kerf")
        if checks_only:
            continue
        compensated.append(replace(lc, pieces=pieces, lines=tuple(shorten_line(ln, h) for ln in lc.lines),
                                   liner=grown(lc.liner, h), waste=waste,
                                   tabs=tuple(snip_lines(p, t, h) for p, t in zip(pieces, lc.tabs))))
    return tidied, tuple(compensated)
