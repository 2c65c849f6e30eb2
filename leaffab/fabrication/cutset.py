"""The whole fabrication of one design: layer pieces in the shared crease-pattern frame, before
and after kerf compensation, and the files they become."""

from __future__ import annotations

from dataclasses import dataclass

from leaffab.fabrication.bed import check_bed
from leaffab.fabrication.collision import pet_adhesive_names
from leaffab.fabrication.finish import finish_layers
from leaffab.fabrication.kerf import check_features, kerf_for
from leaffab.fabrication.laminate import LayerCut, PartNames, check_sections, crease_laminate
from leaffab.fabrication.marks import marks_for
from leaffab.fabrication.names import crease_between, panel_label
from leaffab.fabrication.stiffener import pet_strips

__all__ = ["Fabrication", "LayerCut", "check_leaf", "cut_outputs", "layer_label", "leaf_layers"]


@dataclass(frozen=True, eq=False)
class Fabrication:
    """Everything :func:`leaffab.asbuilt.fabricate` computed; ``nominal`` is the designed (as-cut)
    geometry, ``compensated`` what goes into the files; ``springs`` the crease springs of the
    laminate as cut (the PET bond check's moments, :mod:`.peel`), None when not given."""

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
    springs: object = None


def layer_label(design, layer, kerf_mm: float) -> str:
    """The text each layer file of the leaf carries: layer, material, thickness, design and kerf."""
    s = layer.spec
    return f"{s.name} - {s.material} - {s.thickness_mm:g} mm - {design.name} - kerf {kerf_mm:g} mm"


def leaf_layers(plan, covers: dict, perforations: dict, *, kerf_mm: float | None = None,
                springs=None) -> Fabrication:
    """Build every layer of the leaf of ``plan`` (docs/model.md §8) and compensate it for the kerf.

    ``plan`` and ``covers`` are the crease plan and PET covers of the laminate as cut and
    ``perforations`` (crease -> :class:`~leaffab.pattern.perforation.Perforation`) the PET cuts on
    them, all from the as-built model (:func:`leaffab.asbuilt.solve`); :func:`leaffab.asbuilt.fabricate`
    is the design-level entry point. ``springs`` (the as-built model's crease springs) go with the
    result for the PET bond check. ``kerf_mm`` overrides ``[fabrication].kerf_mm``. Raises
    :class:`LeaffabError` naming the crease and layer where the comb cannot be collision-free, the
    feature the kerf would erase, or the sheet size the part needs.
    """
    return _leaf(plan, covers, perforations, kerf_mm=kerf_mm, springs=springs, checks_only=False)


def check_leaf(plan, covers: dict, perforations: dict, *, kerf_mm: float | None = None,
               sections_checked: set | None = None) -> None:
    """Every check :func:`leaf_layers` makes, in the same order and on the same geometry, without
    what no check reads (the liner strips, the kerf-compensated outlines, the marks): it raises
    what :func:`leaf_layers` raises and returns None where that returns a fabrication. A trial cut
    of the design-space map (:mod:`leaffab.asbuilt.design_space`) is this. ``sections_checked``
    is :func:`~.laminate.check_sections`' ``checked`` (shared by trial cuts of one stack)."""
    _leaf(plan, covers, perforations, kerf_mm=kerf_mm, springs=None, checks_only=True,
          sections_checked=sections_checked)


def _leaf(plan, covers, perforations, *, kerf_mm, springs, checks_only: bool, sections_checked=None):
    design, pattern = plan.design, plan.pattern
    fab = design.fabrication
    comb = fab.comb
    kerf = kerf_for(design, kerf_mm)
    from leaffab.limits import check_cut_file_perforations

    check_cut_file_perforations(sum(p.n_cuts for p in perforations.values()),
                                cut_length_mm=design.pet.cut_length_mm, gap_mm=design.pet.gap_mm)
    frames, stack, ranges = plan.frames, plan.stack, plan.ranges
    gaps, half_widths, layouts = plan.gaps, plan.half_widths, plan.layouts

    # Before any geometry: a tooth narrower than the kerf (or than nothing) is refused at once,
    # where building the comb first would take minutes for a pitch of a few micrometres.
    check_features(kerf, comb=comb, gaps={(f.label, k): g.gap_mm for f in frames for k, g in gaps[f.crease].items()},
                   pet=design.pet, has_cuts=any(p.n_cuts for p in perforations.values()))

    check_sections(plan, checked=sections_checked)

    faces = list(plan.faces)
    outline = plan.outline
    degree: dict[int, int] = {}
    for f in frames:
        for vtx in f.vertices:
            degree[vtx] = degree.get(vtx, 0) + 1
    # a crease ending at a free edge of the leaf is cut out past it
    extend = {f.crease: tuple(half_widths[f.crease] + 2.0 if degree[v] == 1 else 0.0 for v in f.vertices)
              for f in frames}
    strips = pet_strips(plan, covers, perforations)
    panel_names = tuple(panel_label(pattern, i) for i in range(len(faces)))
    nominal = list(crease_laminate(plan, strips, extend=extend, names=PartNames(panel_names),
                                   liner=not checks_only).with_carrier().layers)
    pet_glue = pet_adhesive_names(stack)

    longest = max((layer_label(design, s, kerf) for s in stack), key=len)
    marks = None if checks_only else marks_for(outline.bounds, longest,
                                               hole_diameter_mm=fab.pin_diameter_mm + fab.pin_clearance_mm)
    # the files are turned by 90 deg where that is what fits the bed (leaffab.fabrication.bed)
    check_bed(outline.bounds, longest, hole_diameter_mm=fab.pin_diameter_mm + fab.pin_clearance_mm,
              sheet_mm=fab.sheet_mm)

    def between(lc):
        per_panel = lc.layer.role == "panel" or (lc.layer.role == "adhesive" and lc.layer.name not in pet_glue)
        return (lambda i, j: crease_between(frames, i, j)) if per_panel else None

    nominal, compensated = finish_layers(nominal, kerf_mm=kerf, between=between, checks_only=checks_only)
    if checks_only:
        return None
    return Fabrication(design, pattern, frames, stack, ranges, gaps, half_widths, layouts, strips, marks, kerf,
                       nominal, compensated, plan, springs)


def cut_outputs(design, *, fab: Fabrication, formats=("dxf", "svg"), dxf_version: str = "R2010",
                plan=None) -> dict[str, bytes]:
    """File name -> contents: ``<layer>.<fmt>`` for every layer and format, ``manifest.json`` and
    ``assembly.md`` of the fabrication ``fab`` (:func:`leaffab.asbuilt.fabricate`); ``dxf_version``
    is the DXF writer's (see :func:`leaffab.writers.get_writer`). The files are drawn from the shop
    plan (:func:`leaffab.fabrication.shop.shop_plan`: placement on the bed, kiss cuts, test squares),
    ``plan`` when the caller has made it already (``build`` shares it with the report)."""
    from leaffab.fabrication.assembly import assembly_markdown
    from leaffab.fabrication.layout import sheet_drawing
    from leaffab.fabrication.manifest import manifest_json
    from leaffab.fabrication.shop import shop_plan
    from leaffab.writers import get_writer

    plan = shop_plan(fab) if plan is None else plan
    writers = {fmt: get_writer(fmt, dxf_version=dxf_version) for fmt in formats}
    out: dict[str, bytes] = {}
    for sheet in plan.sheets:
        drawing = sheet_drawing(plan, sheet, label=layer_label(design, sheet.layer, fab.kerf_mm))
        for fmt in formats:
            out[f"{sheet.name}.{fmt}"] = writers[fmt](drawing)
    out["manifest.json"] = manifest_json(fab, formats=formats, plan=plan).encode()
    out["assembly.md"] = assembly_markdown(fab, plan=plan).encode()
    return out
