"""The whole fabrication of one design: layer pieces in the shared crease-pattern frame, before
and after kerf compensation, and the files they become."""

from __future__ import annotations

from dataclasses import dataclass

from shapely.geometry import Polygon

from leaffab.errors import naming_design_file
from leaffab.fabrication.adhesive import adhesive_pieces, liner_layers, liner_strips
from leaffab.fabrication.carrier import carrier_for
from leaffab.fabrication.collision import check_crease, pet_adhesive_names
from leaffab.fabrication.comb import crease_cut
from leaffab.fabrication.finish import finish_layers
from leaffab.fabrication.hinge import hinge_pieces
from leaffab.fabrication.kerf import check_features, kerf_for
from leaffab.fabrication.bed import check_bed
from leaffab.fabrication.marks import marks_for
from leaffab.fabrication.names import crease_between, panel_label
from leaffab.fabrication.panels import panel_pieces
from leaffab.fabrication.stiffener import check_bond, pet_strips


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


@dataclass(frozen=True, eq=False)
class Fabrication:
    """Everything :func:`fabricate` computed; ``nominal`` is the designed (as-cut) geometry,
    ``compensated`` what goes into the files."""

    design: object
    pattern: object
    frames: tuple
    stack: tuple
    ranges: object
    gaps: dict
    half_widths: dict
    layouts: dict
    strips: tuple
    marks: object
    kerf_mm: float
    nominal: tuple[LayerCut, ...]
    compensated: tuple[LayerCut, ...]
    plan: object = None


def _label(design, layer, kerf_mm: float) -> str:
    s = layer.spec
    return f"{s.name} - {s.material} - {s.thickness_mm:g} mm - {design.name} - kerf {kerf_mm:g} mm"


def fabricate(design, *, kerf_mm: float | None = None, suggest: bool = True) -> Fabrication:
    """Build every layer of ``design`` (docs/model.md §8) and compensate it for the kerf.

    ``kerf_mm`` overrides ``[fabrication].kerf_mm``. Raises :class:`LeaffabError` naming the design
    file and the crease and layer where the comb cannot be collision-free, the feature the kerf
    would erase, or the sheet size the part needs. A design refused for a physical reason
    names a change that makes it cut, tried first (``suggest=False`` skips the trying).
    """
    from leaffab.fabrication.refusal import Refusal, with_suggestion

    with naming_design_file(design):
        try:
            return _fabricate(design, kerf_mm=kerf_mm)
        except Refusal as exc:
            if not suggest:
                raise
            raise with_suggestion(exc, design, lambda d: _fabricate(d, kerf_mm=kerf_mm)) from None


def _fabricate(design, *, kerf_mm: float | None) -> Fabrication:
    from leaffab.fabrication.plan import laminate_plan
    from leaffab.pattern import pattern_for

    fab = design.fabrication
    comb = fab.comb
    kerf = kerf_for(design, kerf_mm)
    from leaffab.limits import check_comb_teeth, check_cut_file_perforations

    pattern = pattern_for(design)
    # Before any geometry: the comb's size grows with crease length / tooth pitch.
    check_comb_teeth(float(sum(pattern.edge_lengths_mm[e] for e, r in enumerate(pattern.edges_role)
                               if r in ("main_inner", "main_outer", "sub", "boundary"))), comb.tooth_pitch_mm)
    lam = laminate_plan(design, pattern)
    plan, springs = lam.plan, lam.springs
    check_cut_file_perforations(sum(p.n_cuts for p in springs.perforations.values()),
                                cut_length_mm=design.pet.cut_length_mm, gap_mm=design.pet.gap_mm)
    frames, stack, ranges = plan.frames, plan.stack, plan.ranges
    gaps, half_widths, layouts = plan.gaps, plan.half_widths, plan.layouts

    # Before any geometry: a tooth narrower than the kerf (or than nothing) is refused at once,
    # where building the comb first would take minutes for a pitch of a few micrometres.
    check_features(kerf, comb=comb, gaps={(f.label, k): g.gap_mm for f in frames for k, g in gaps[f.crease].items()},
                   pet=design.pet, has_cuts=any(p.n_cuts for p in springs.perforations.values()))

    checked = set()
    pet_creases = {f.crease for f in frames if f.role in design.pet.creases}
    for f in frames:
        v_range, m_range = plan.range_rad(f.crease)
        g = {k: lg.gap_mm for k, lg in gaps[f.crease].items()}
        carries = f.crease in pet_creases
        adhesive_edge = half_widths[f.crease] + fab.adhesive_inset_mm
        pet_edge = adhesive_edge if carries else plan.pet_keepout[f.crease]
        toothed = plan.toothed[f.crease]
        key = (tuple(sorted((k, round(x, 9), toothed[k]) for k, x in g.items())), round(v_range, 9),
               round(m_range, 9), round(adhesive_edge, 9), round(pet_edge, 9), carries)
        if key in checked:
            continue
        check_crease(label=f.label, layers=stack, gaps=g, depth_mm=comb.tooth_depth_mm, adhesive_edge_mm=adhesive_edge,
                     valley_rad=v_range, mountain_rad=m_range, toothed=toothed, pet_edge_mm=pet_edge,
                     carries_pet=carries)
        checked.add(key)

    faces = list(plan.faces)
    outline = plan.outline

    degree: dict[int, int] = {}
    for f in frames:
        for vtx in f.vertices:
            degree[vtx] = degree.get(vtx, 0) + 1

    extend = {f.crease: tuple(half_widths[f.crease] + 2.0 if degree[v] == 1 else 0.0 for v in f.vertices)
              for f in frames}
    strips = pet_strips(plan, lam.covers, springs.perforations)
    liners = liner_layers(stack)
    panel_names = tuple(panel_label(pattern, i) for i in range(len(faces)))
    pet_glue = pet_adhesive_names(stack)
    nominal = []
    for s in stack:
        if s.role == "panel":
            cuts = [crease_cut(f, layouts[f.crease], gap_mm=gaps[f.crease][s.name].gap_mm,
                               depth_mm=comb.tooth_depth_mm, side_clearance_mm=comb.side_clearance_mm,
                               extend_start_mm=extend[f.crease][0], extend_end_mm=extend[f.crease][1],
                               teeth=plan.toothed[f.crease][s.name])
                    for f in frames]
            pieces = panel_pieces(s.name, outline, faces, cuts, names=panel_names)
            nominal.append(LayerCut(s, pieces, panel_names))
        elif s.role == "adhesive" and s.name in pet_glue:
            nominal.append(LayerCut(s, tuple(b for st in strips for b in st.bonds),
                                    tuple(f"adhesive of the PET strip on {st.frame.label}, {side} side"
                                          for st in strips for side in ("left", "right")[:len(st.bonds)])))
        elif s.role == "adhesive":
            pieces = adhesive_pieces(s.name, faces, outline, frames, half_widths, inset_mm=fab.adhesive_inset_mm,
                                     extend=extend, names=panel_names)
            liner = (liner_strips(frames, half_widths, outline, extra_mm=fab.adhesive_inset_mm, extend=extend)
                     if s.name in liners else ())
            nominal.append(LayerCut(s, pieces, tuple(f"adhesive of {nm}" for nm in panel_names),
                                    liner=liner))
        elif s.role == "hinge":
            nominal.append(LayerCut(s, hinge_pieces(outline), ("hinge",)))
        else:
            carrier = carrier_for([st.strip for st in strips], [st.frame for st in strips], layer_name=s.name)
            nominal.append(LayerCut(s, tuple(st.strip for st in strips),
                                    tuple(f"PET strip on {st.frame.label}" for st in strips),
                                    lines=tuple(c for st in strips for c in st.cuts),
                                    waste=carrier.waste, tabs=carrier.tabs))

    for lc in nominal:
        if lc.layer.role == "stiffener":
            bonded = min((p for p in nominal if p.layer.role == "panel"),
                         key=lambda p: abs(p.layer.index - lc.layer.index))
            check_bond(strips, frames, bonded.layer.name, bonded.pieces, design.pet, names=bonded.names)

    longest = max((_label(design, s, kerf) for s in stack), key=len)
    marks = marks_for(outline.bounds, longest, hole_diameter_mm=fab.pin_diameter_mm + fab.pin_clearance_mm)
    # the files are turned by 90 deg where that is what fits the bed (leaffab.fabrication.bed)
    check_bed(outline.bounds, longest, hole_diameter_mm=fab.pin_diameter_mm + fab.pin_clearance_mm,
              sheet_mm=fab.sheet_mm)

    def between(lc):
        per_panel = lc.layer.role == "panel" or (lc.layer.role == "adhesive" and lc.layer.name not in pet_glue)
        return (lambda i, j: crease_between(frames, i, j)) if per_panel else None

    nominal, compensated = finish_layers(nominal, kerf_mm=kerf, between=between)
    return Fabrication(design, pattern, frames, stack, ranges, gaps, half_widths, layouts, strips, marks, kerf,
                       nominal, compensated, plan)


def cut_outputs(design, *, formats=("dxf", "svg"), kerf_mm: float | None = None, fab: Fabrication | None = None,
                dxf_version: str = "R2010") -> dict[str, bytes]:
    """File name -> contents: ``<layer>.<fmt>`` for every layer and format, ``manifest.json`` and
    ``assembly.md``. ``fab`` reuses an already computed :func:`fabricate` result; ``dxf_version``
    is the DXF writer's (see :func:`leaffab.writers.get_writer`). The files are drawn from the shop
    plan (:func:`leaffab.fabrication.shop.shop_plan`: placement on the bed, kiss cuts, test squares)."""
    from leaffab.fabrication.assembly import assembly_markdown
    from leaffab.fabrication.layout import sheet_drawing
    from leaffab.fabrication.manifest import manifest_json
    from leaffab.fabrication.shop import shop_plan
    from leaffab.writers import get_writer

    if fab is None:
        fab = fabricate(design, kerf_mm=kerf_mm)
    plan = shop_plan(fab)
    writers = {fmt: get_writer(fmt, dxf_version=dxf_version) for fmt in formats}
    out: dict[str, bytes] = {}
    for sheet in plan.sheets:
        drawing = sheet_drawing(plan, sheet, label=_label(design, sheet.layer, fab.kerf_mm))
        for fmt in formats:
            out[f"{sheet.name}.{fmt}"] = writers[fmt](drawing)
    out["manifest.json"] = manifest_json(fab, formats=formats, plan=plan).encode()
    out["assembly.md"] = assembly_markdown(fab, plan=plan).encode()
    return out
