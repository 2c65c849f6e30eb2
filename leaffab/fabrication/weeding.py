"""Weeding from the geometry as cut (docs/model.md §8): every piece of waste of every layer,
found from the kerf-compensated paths that are written into the files.

The beam burns half a kerf on each side of every path (a round spot), so what is left of a sheet
is the sheet less every path grown by half a kerf; each connected part of it is a piece. A piece is
a part of the layer when it is mostly one of the layer's parts (:attr:`.shop.Sheet.parts`), the
sheet round the leaf when it reaches the sheet's edge, a hole's disc when it lies in a registration
hole, and otherwise waste, named by where it lies (inside the leaf: in the crease bands; in a test
square). Each material of a sheet is cut by its own paths: a kiss cut parts an adhesive and the
liner above it, not the liner below; a liner cut parts the top liner only.

:func:`weeding_items` gives, per layer and kind of waste, the number of pieces and their area, with
the step of ``assembly.md`` they come off in (a key that :mod:`.assembly` numbers).
"""

from __future__ import annotations

from dataclasses import dataclass

import shapely
from shapely.geometry import Point, box

MIN_BURN_MM = 1e-6
"""Half-width of the burn of a path when the kerf is 0: the path still parts the sheet."""
SPOT_SEGMENTS = 8
"""Segments per quarter circle of the round spot's arcs at path corners (shapely's default): where
two pieces' paths run one kerf apart, their burns just meet, and a coarser arc would open or close
such a link and so join or part two pieces of waste."""
SPECK_MM2 = 0.01
"""Pieces smaller than this are where two burns almost meet: ash, not a piece to weed."""


@dataclass(frozen=True)
class WeedItem:
    """``pieces`` pieces of ``what`` (``area_mm2`` together) of layer ``layer`` come off in the
    step with key ``step``."""

    layer: str
    what: str
    pieces: int
    area_mm2: float
    step: str


def burn(paths, half_kerf_mm: float):
    """The region the beam removes along ``paths`` (Polygons: their rings; LineStrings; and
    ``(centre, radius)`` circles)."""
    h = max(half_kerf_mm, MIN_BURN_MM)
    lines = []
    for g in paths:
        if isinstance(g, tuple):
            (c, r) = g
            lines.append(Point(c).buffer(r, quad_segs=32).exterior)
        elif g.geom_type == "Polygon":
            lines += [g.exterior, *g.interiors]
        else:
            lines.append(g)
    return shapely.union_all(shapely.buffer(lines, h, quad_segs=SPOT_SEGMENTS)) if lines else None


def pieces_left(material, paths, half_kerf_mm: float):
    """The connected pieces a sheet ``material`` (a Polygon) falls into when ``paths`` are cut."""
    b = burn(paths, half_kerf_mm)
    rest = material if b is None else material.difference(b)
    return [p for p in getattr(rest, "geoms", [rest]) if p.geom_type == "Polygon" and p.area >= SPECK_MM2]


def classify(piece, *, parts_union, sheet_edge, holes, leaf, tests) -> str:
    """``part``, ``sheet`` (round the leaf, reaching the sheet's edge), ``disc``, ``band`` (waste
    inside the leaf), ``test`` (waste in a test square) or ``chip`` (any other waste)."""
    if (parts_union is not None and parts_union.intersects(piece)
            and piece.intersection(parts_union).area > 0.5 * piece.area):
        return "part"
    if piece.distance(sheet_edge) < 1e-6:
        return "sheet"
    for c, r in holes:
        if Point(c).buffer(r + 1e-6).contains(piece):
            return "disc"
    p = piece.representative_point()
    if leaf.contains(p):
        return "band"
    if any(t.contains(p) for t in tests):
        return "test"
    return "chip"


def _count(pieces, label):
    got = [p for p in pieces if p[0] == label]
    return len(got), sum(p[1].area for p in got)


def _sheet_pieces(plan, sheet, material, names, *, extra_paths=(), parts=None):
    """(class, piece) of a material of ``sheet`` cut by its laser layers ``names``."""
    h = plan.kerf_mm / 2
    paths = [g for n in names for g in sheet.paths.get(n, ())] + list(extra_paths)
    if "REGISTRATION" in names:
        paths += [(c, plan.hole_path_radius_mm) for c in plan.holes]
    if "FRAME" in names:
        paths.append(plan.frame_path)
    parts = sheet.parts + sheet.test_parts if parts is None else parts
    pu = shapely.union_all(list(parts)) if parts else None
    if pu is not None:
        shapely.prepare(pu)
    edge = material.exterior
    holes = [(c, plan.hole_path_radius_mm) for c in plan.holes]
    return [(classify(p, parts_union=pu, sheet_edge=edge, holes=holes, leaf=plan.outline, tests=plan.tests.squares), p)
            for p in pieces_left(material, paths, h)]


def _items(layer, pieces, table) -> list[WeedItem]:
    out = []
    for label, what, step in table:
        n, a = _count(pieces, label)
        if n:
            out.append(WeedItem(layer, what, n, a, step))
    return out


def _largest_per_part(pieces, parts):
    """(the largest piece of each part, the other pieces): where paths of neighbouring parts meet
    at a narrow tip they may cut a bit off a part."""
    best: dict[int, object] = {}
    rest = []
    for p in pieces:
        k = max(range(len(parts)), key=lambda i: p.intersection(parts[i]).area)
        if k not in best or p.area > best[k].area:
            if k in best:
                rest.append(best[k])
            best[k] = p
        else:
            rest.append(p)
    return [best[k] for k in sorted(best)], rest


def _frame_material(plan):
    x0, y0, x1, y1 = plan.marks.frame_mm
    return box(x0, y0, x1, y1)


def _film_waste(plan, sheet, pieces):
    """Split the liner film's adhesive web where it tears: along the leaf's edge and a test
    square's edge; the parts of it that hold no adhesive piece are the bands' adhesive."""
    pu = shapely.union_all(list(sheet.parts + sheet.test_parts))
    band, test = [], []
    for label, p in pieces:
        if label not in ("sheet", "part"):
            continue
        for region, into in ((plan.outline, band), *((t, test) for t in plan.tests.squares)):
            inside = p.intersection(region)
            for q in getattr(inside, "geoms", [inside]):
                if q.geom_type == "Polygon" and q.area >= SPECK_MM2 and q.intersection(pu).area < 0.5 * q.area:
                    into.append(q)
    return band, test


def weeding_items(plan) -> tuple[WeedItem, ...]:
    """Every piece of waste of every layer of the shop plan, in stack order (see the module
    docstring)."""
    out: list[WeedItem] = []
    for sheet in plan.sheets:
        if sheet.empty:
            continue
        n, kind = sheet.name, sheet.process.sheet
        full = _frame_material(plan)
        if kind in ("panel_loose", "panel_stack"):
            pieces = _sheet_pieces(plan, sheet, full, ("REGISTRATION", "FRAME", "TEST", "CUT"))
            stack = kind == "panel_stack"
            out += _items(n, pieces, [
                ("disc", "registration hole discs", f"loose:{n}"),
                ("band", "crease-band waste inside the leaf" + (" (on the liner strips)" if stack else ""),
                 f"weed:{n}" if stack else "turn"),
                ("chip", "loose chips", f"cut:{n}" if stack else f"loose:{n}"),
                ("test", "test-square gap waste", "test" if stack else "free"),
                ("sheet", "sheet round the leaf", "free"),
            ])
        elif kind == "hinge":
            pieces = _sheet_pieces(plan, sheet, full, ("REGISTRATION", "FRAME", "TEST", "CUT"))
            out += _items(n, pieces, [("disc", "registration hole discs", f"loose:{n}"),
                                      ("sheet", "sheet round the leaf", "free")])
        elif kind == "liner_film":
            glue = _sheet_pieces(plan, sheet, full, ("REGISTRATION", "FRAME", "KISS"))
            band, test = _film_waste(plan, sheet, glue)
            liner = _sheet_pieces(plan, sheet, full, ("REGISTRATION", "FRAME", "KISS", "LINER"),
                                  parts=sheet.liner_parts)
            strips, bits = _largest_per_part([p for label, p in liner if label == "part"], sheet.liner_parts)
            leaf_strips = [p for p in strips if plan.outline.contains(p.representative_point())]
            test_strips = [p for p in strips if not plan.outline.contains(p.representative_point())]
            liner_chips = bits + [p for label, p in liner if label in ("band", "chip", "test")]
            web = [p for label, p in liner if label == "sheet"]
            out += _items(n, glue, [("disc", "registration hole discs", f"loose:{n}")])
            out.append(WeedItem(n, "bottom liner, whole", 1, full.area, f"lay:{n}"))
            out += [WeedItem(n, "top liner round the strips, one sheet", len(web), sum(p.area for p in web),
                             f"lay:{n}")] if web else []
            out += [WeedItem(n, w, len(ps), sum(p.area for p in ps), step) for w, ps, step in (
                ("liner strips along the creases", leaf_strips, "strips"),
                ("liner bits cut off where the strips meet", liner_chips, "strips"),
                ("crease-band adhesive under the strips", band, "strips"),
                ("test-square liner strips", test_strips, "test"),
                ("test-square band adhesive", test, "test")) if ps]
        elif kind == "transfer_tape":
            if sheet.patch is not None:
                glue = _sheet_pieces(plan, sheet, sheet.patch, ("KISS",))
                card = _sheet_pieces(plan, sheet, full, ("REGISTRATION", "FRAME", "WINDOW"), parts=())
                out += _items(n, card, [("disc", "carrier: registration hole discs", f"loose:{n}")])
                out += _items(n, [("window", p) for label, p in card if label in ("chip", "band", "test")],
                              [("window", "carrier: the window", f"loose:{n}")])
            else:
                glue = _sheet_pieces(plan, sheet, full, ("REGISTRATION", "FRAME", "KISS"))
            out += _items(n, glue, [
                ("disc", "registration hole discs", f"loose:{n}"),
                ("sheet", "adhesive round the pieces (off the liner)", f"transfer:{n}"),
                ("band", "adhesive in the crease bands (off the liner)", f"transfer:{n}"),
                ("chip", "adhesive chips (off the liner)", f"transfer:{n}"),
                ("test", "test-square adhesive waste (off the liner)", f"transfer:{n}"),
            ])
            out.append(WeedItem(n, "liner, whole", 1, (sheet.patch or full).area, f"transfer:{n}"))
            if sheet.patch is not None:
                out.append(WeedItem(n, "carrier sheet", 1, full.area - sheet.window.area, f"transfer:{n}"))
        else:
            material = sheet.patch if sheet.patch is not None else full
            names = ("CUT",) if sheet.patch is not None else ("REGISTRATION", "FRAME", "CUT")
            pet = _sheet_pieces(plan, sheet, material, names)
            slots = [p for label, p in pet if label in ("band", "chip", "test")]
            carrier = [p for label, p in pet if label == "sheet"]
            out += _items(n, pet, [("disc", "registration hole discs", f"loose:{n}")])
            if sheet.patch is not None:
                card = _sheet_pieces(plan, sheet, full, ("REGISTRATION", "FRAME", "WINDOW"), parts=())
                out += _items(n, card, [("disc", "carrier: registration hole discs", f"loose:{n}")])
                out += _items(n, [("window", p) for label, p in card if label in ("chip", "band", "test")],
                              [("window", "carrier: the window", f"loose:{n}")])
            if slots:
                out.append(WeedItem(n, "waste slots round the strips", len(slots), sum(p.area for p in slots),
                                    f"loose:{n}"))
            if carrier:
                # the strips hang in it by their tabs until these are cut after bonding
                strips = shapely.union_all(list(sheet.parts)) if sheet.parts else None
                area = sum(p.area for p in carrier) - (strips.area if strips is not None else 0.0)
                out.append(WeedItem(n, "strip carrier (after the tabs are cut)", len(carrier), area, f"pet:{n}"))
            if sheet.patch is not None:
                out.append(WeedItem(n, "carrier sheet", 1, full.area - sheet.window.area, f"pet:{n}"))
    return tuple(out)
