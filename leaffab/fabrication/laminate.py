"""The one layer builder of leaffab: a crease plan and its PET strips become a :class:`Laminate`,
the nominal pieces of every stack layer (docs/model.md §8). The leaf is one laminate; a set of
test coupons is the union of one laminate per coupon, each built from a single-crease plan by the
same function, so a change of how creases are built reaches both.

Like the laminate of foldable_robotics, a :class:`Laminate` is a value: one entry per layer of the
stack, joined side by side with ``|`` (a union of disjoint parts), and checked as a whole: each
panel layer holds exactly one piece per panel (:func:`~.panels.panel_pieces`), a PET strip bonds
only to the two panels of its own crease (:func:`~.stiffener.check_bond`), and the strips of the
stiffener layer hang in their sheet by tabs (:meth:`Laminate.with_carrier`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from shapely.geometry import Polygon


@dataclass(frozen=True, eq=False)
class LayerCut:
    """One layer's geometry: closed pieces (CUT), their names, perforation lines (CUT) and liner
    strips (LINER). A layer whose pieces hang in their sheet by tabs (:mod:`.carrier`) has
    ``waste``, the closed cuts around them (written on CUT instead of the pieces' outlines), and
    ``tabs``, per piece its tab polygons (nominal) or snip lines (compensated)."""

    layer: object
    pieces: tuple[Polygon, ...]
    names: tuple[str, ...]
    lines: tuple = ()
    liner: tuple[Polygon, ...] = ()
    waste: tuple[Polygon, ...] = ()
    tabs: tuple = ()

    def __or__(self, other: LayerCut) -> LayerCut:
        """Both layers' pieces side by side (the parts must not overlap: they are separate parts)."""
        if other.layer.name != self.layer.name:
            raise ValueError(f"cannot join layer {self.layer.name} with layer {other.layer.name}")
        return LayerCut(self.layer, self.pieces + other.pieces, self.names + other.names, self.lines + other.lines,
                        self.liner + other.liner, self.waste + other.waste, self.tabs + other.tabs)


@dataclass(frozen=True, eq=False)
class Laminate:
    """The nominal pieces of one part (or of parts side by side) on every layer of ``stack``, bottom
    to top, and the PET strips among them."""

    stack: tuple
    layers: tuple[LayerCut, ...]
    strips: tuple = ()

    def __or__(self, other: Laminate) -> Laminate:
        """The union of two laminates of the same stack: every layer's pieces side by side."""
        if [s.name for s in self.stack] != [s.name for s in other.stack]:
            raise ValueError("cannot join laminates of different stacks")
        return Laminate(self.stack, tuple(a | b for a, b in zip(self.layers, other.layers)), self.strips + other.strips)

    def layer(self, name: str) -> LayerCut:
        return next(lc for lc in self.layers if lc.layer.name == name)

    def with_carrier(self) -> Laminate:
        """The stiffener layer's strips held in their sheet by tabs (:func:`~.carrier.carrier_for`),
        computed over all strips of the laminate together."""
        from leaffab.fabrication.carrier import carrier_for

        out = []
        for lc in self.layers:
            if lc.layer.role == "stiffener" and self.strips:
                c = carrier_for([st.strip for st in self.strips], [st.frame for st in self.strips],
                                layer_name=lc.layer.name)
                lc = replace(lc, waste=c.waste, tabs=c.tabs)
            out.append(lc)
        return Laminate(self.stack, tuple(out), self.strips)


@dataclass(frozen=True)
class PartNames:
    """What the pieces of one part are called in the files: its panels (face order), its hinge
    film, a PET strip and a side of its adhesive."""

    panels: tuple[str, ...]
    hinge: str = "hinge"
    strip: object = staticmethod(lambda st: f"PET strip on {st.frame.label}")
    strip_glue: object = staticmethod(lambda st, side: f"adhesive of the PET strip on {st.frame.label}, {side} side")


def check_sections(plan, *, checked: set | None = None) -> None:
    """The cross-section sweep (:func:`~.collision.check_crease`) of every crease of ``plan``
    through its designed range (docs/model.md §8), once per distinct cross-section.

    ``checked`` (a set, filled here) carries the cross-sections found clear from one plan to the
    next; only plans of one stack and one ``[fabrication]`` may share it, since the key holds the
    gaps, ranges and edges but not the layers' thicknesses or the tooth depth (the design-space
    map's trial cuts differ in L1 and L2 only)."""
    from leaffab.fabrication.collision import check_crease

    design = plan.design
    fab = design.fabrication
    checked = set() if checked is None else checked
    for f in plan.frames:
        v_range, m_range = plan.range_rad(f.crease)
        g = {k: lg.gap_mm for k, lg in plan.gaps[f.crease].items()}
        carries = f.role in design.pet.creases
        adhesive_edge = plan.half_widths[f.crease] + fab.adhesive_inset_mm
        pet_edge = adhesive_edge if carries else plan.pet_keepout[f.crease]
        toothed = plan.toothed[f.crease]
        key = (tuple(sorted((k, round(x, 9), toothed[k]) for k, x in g.items())), round(v_range, 9),
               round(m_range, 9), round(adhesive_edge, 9), round(pet_edge, 9), carries)
        if key in checked:
            continue
        check_crease(label=f.label, layers=plan.stack, gaps=g, depth_mm=fab.comb.tooth_depth_mm,
                     adhesive_edge_mm=adhesive_edge, valley_rad=v_range, mountain_rad=m_range, toothed=toothed,
                     pet_edge_mm=pet_edge, carries_pet=carries)
        checked.add(key)


def crease_laminate(plan, strips, *, extend: dict, names: PartNames, liner: bool = True) -> Laminate:
    """Every layer of the part of ``plan`` with the PET strips ``strips``
    (:func:`~.stiffener.pet_strips`): paper panels cut along every crease by the layer's comb or
    set-back, adhesive kept out of the crease bands (its liner strips where the layer keeps one),
    the PET's own adhesive under the strips' bonds, the nylon hinge over the whole outline and the
    PET strips with their perforation lines. ``extend`` (crease -> run-out at its start and end, mm)
    carries a crease cut out past a free edge. Checks that each strip bonds only to its own panels.
    ``liner`` False leaves the liner strips out (nothing is checked on them: a trial cut's verdict
    does not need them).
    """
    from leaffab.fabrication.adhesive import adhesive_pieces, liner_layers, liner_strips
    from leaffab.fabrication.collision import pet_adhesive_names
    from leaffab.fabrication.comb import crease_cut
    from leaffab.fabrication.hinge import hinge_pieces
    from leaffab.fabrication.panels import panel_pieces
    from leaffab.fabrication.stiffener import check_bond

    design, stack, frames = plan.design, plan.stack, plan.frames
    fab, comb = design.fabrication, design.fabrication.comb
    faces, outline = list(plan.faces), plan.outline
    liners = liner_layers(stack)
    pet_glue = pet_adhesive_names(stack)
    layers = []
    cut_memo: dict = {}  # frame-local crease cuts, shared by the cells and the paper layers
    for s in stack:
        if s.role == "panel":
            cuts = [crease_cut(f, plan.layouts[f.crease], gap_mm=plan.gaps[f.crease][s.name].gap_mm,
                               depth_mm=comb.tooth_depth_mm, side_clearance_mm=comb.side_clearance_mm,
                               extend_start_mm=extend[f.crease][0], extend_end_mm=extend[f.crease][1],
                               teeth=plan.toothed[f.crease][s.name], memo=cut_memo)
                    for f in frames]
            layers.append(LayerCut(s, panel_pieces(s.name, outline, faces, cuts, names=names.panels), names.panels))
        elif s.role == "adhesive" and s.name in pet_glue:
            layers.append(LayerCut(s, tuple(b for st in strips for b in st.bonds),
                                   tuple(names.strip_glue(st, side) for st in strips
                                         for side in ("left", "right")[:len(st.bonds)])))
        elif s.role == "adhesive":
            pieces = adhesive_pieces(s.name, faces, outline, frames, plan.half_widths, inset_mm=fab.adhesive_inset_mm,
                                     extend=extend, names=names.panels)
            kept = (liner_strips(frames, plan.half_widths, outline, extra_mm=fab.adhesive_inset_mm, extend=extend)
                    if liner and s.name in liners else ())
            layers.append(LayerCut(s, pieces, tuple(f"adhesive of {nm}" for nm in names.panels), liner=kept))
        elif s.role == "hinge":
            layers.append(LayerCut(s, hinge_pieces(outline), (names.hinge,)))
        else:
            layers.append(LayerCut(s, tuple(st.strip for st in strips), tuple(names.strip(st) for st in strips),
                                   lines=tuple(c for st in strips for c in st.cuts)))
    lam = Laminate(tuple(stack), tuple(layers), tuple(strips))
    for lc in lam.layers:
        if lc.layer.role == "stiffener":
            bonded = min((p for p in lam.layers if p.layer.role == "panel"),
                         key=lambda p: abs(p.layer.index - lc.layer.index))
            check_bond(strips, frames, bonded.layer.name, bonded.pieces, design.pet, names=bonded.names)
    return lam
