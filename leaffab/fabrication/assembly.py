"""``assembly.md``: the pin jig, then stacking, cutting and weeding steps in order, after the
paper's Methods (stacked lamination, ADTA liner left on along the creases while the top paper is
cut on the stack, PET bonded last) and docs/model.md §8.

Every count in it (panels, loose waste chips, waste pieces, liner strips, tabs) is computed from
the geometry that goes into the files, and the steps follow the stack's roles, so a stack with
another layer (a PET adhesive, a second paper) gets its own step.
"""

from __future__ import annotations

from dataclasses import dataclass

CUT_LOOSE = "`REGISTRATION`, `ENGRAVE`, `CUT`"
ON_STACK_OFF = "switch off `REGISTRATION` (the pins are in those holes), `ENGRAVE` and `FRAME`"


@dataclass(frozen=True)
class Waste:
    """The loose waste a layer's cut leaves: ``chips`` bits of material not joined to the sheet
    around the part, the smallest ``smallest_mm2``."""

    chips: int
    smallest_mm2: float


def layer_waste(lc, frame_mm, kerf_mm: float) -> Waste:
    """Loose waste of one kerf-compensated layer ``lc``: the beam burns half a kerf on each side
    of every path, so material is left between pieces only where their paths are more than a kerf
    apart; what is left there and does not reach the sheet's edge falls out as a chip. (Cut waste
    outlines, as round the PET strips, are chips themselves.)"""
    import shapely
    from shapely.geometry import box

    h = kerf_mm / 2
    sheet = box(*frame_mm)
    if lc.waste:
        loose = [w.buffer(-h, join_style="mitre") if h > 0 else w for w in lc.waste]
    else:
        burnt = shapely.union_all([p.buffer(h, join_style="mitre") if h > 0 else p for p in lc.pieces])
        rest = sheet.difference(burnt)
        loose = [p for p in getattr(rest, "geoms", [rest]) if not p.intersects(sheet.exterior)]
    # specks below 0.01 mm^2 are where two burn bands almost meet: ash, not a chip to weed
    loose = [p for p in loose if p.area >= 0.01]
    return Waste(len(loose), min((p.area for p in loose), default=0.0))


def waste_under_hinge(lc, hinge_outline) -> tuple[int, float]:
    """(pieces, total area mm^2) of a panel layer's waste (as designed) that lies inside the
    hinge's outline: joined to the sheet while the stack is built, it comes loose in the crease
    bands, where no adhesive holds it, once the leaf is cut free along that outline."""
    import shapely

    rest = hinge_outline.difference(shapely.union_all(list(lc.pieces)))
    loose = [p for p in getattr(rest, "geoms", [rest]) if p.area >= 0.01]
    return len(loose), sum(p.area for p in loose)


def stack_line(stack) -> str:
    return ", ".join(f"`{s.name}` ({s.spec.material}, {s.spec.thickness_mm:g} mm)" for s in stack)


def assembly_markdown(fab) -> str:
    d = fab.design
    stack = fab.stack
    by_name = {lc.layer.name: lc for lc in fab.nominal}
    as_cut = {lc.layer.name: lc for lc in fab.compensated}
    hinge = next(s for s in stack if s.role == "hinge")
    bands = sorted({round(h, 2) for h in fab.half_widths.values()})
    pin = d.fabrication.pin_diameter_mm
    hole = pin + d.fabrication.pin_clearance_mm
    n_panels = len(fab.pattern.faces)
    lines = [
        f"# Assembly of {d.name}",
        "",
        f"Layers bottom to top: {stack_line(stack)}.",
        "",
        f"All files share one frame (mm) and the same three registration holes (`REGISTRATION`, {hole:g} mm for "
        f"{pin:g} mm pins); the cut contours are already compensated for a kerf of {fab.kerf_mm:g} mm. `ENGRAVE` "
        "holds the label and a 10 mm scale square: measure it on the first sheet before going on. `FRAME` is the "
        "sheet outline; cut it last, only on a loose sheet, to trim it. Each file lists what is inside an outline "
        "before the outline, so cut each layer in file order.",
        f"Crease bands (teeth and gaps, no adhesive) are {', '.join(f'{b:g}' for b in bands)} mm wide on each side of "
        "the crease line; see `manifest.json` (`creases`) for every crease.",
        "",
        "## The pin jig",
        "",
        "1. Tape a flat base board (3 mm MDF or acrylic, larger than the frame) to the laser bed; it stays there, "
        "untouched, for the whole job, so the laser's frame and the pins agree.",
        f"2. Cut the `REGISTRATION` layer of any file into the board and press {pin:g} mm dowel pins into the three "
        f"holes (a drop of glue takes up the {d.fabrication.pin_clearance_mm:g} mm clearance). Three holes at three "
        "corners only fit one way round, so a flipped or turned sheet will not go on.",
        "3. A loose sheet is cut with the pins pulled: tape it flat on the board, cut its `REGISTRATION` holes first, "
        "push the pins back through them, then cut the rest. Set the focus on the sheet each time.",
        "",
        "## Laser layers per file",
        "",
        "| file | cut where | layers on | layers off |",
        "| --- | --- | --- | --- |",
    ]
    above = False
    table = []
    for s in stack:
        f = f"`{s.name}.dxf`"
        if s.role == "hinge":
            table.append(f"| {f} | its `REGISTRATION` on the loose film; its `CUT` last, on the whole stack | "
                         f"`REGISTRATION` (loose), `CUT` (stack) | on the stack: `REGISTRATION`, `ENGRAVE`, `FRAME` |")
            above = True
        elif s.role == "panel" and above:
            table.append(f"| {f} | on the stack | `CUT` | `REGISTRATION`, `ENGRAVE`, `FRAME` |")
        else:
            extra = ", `LINER` (top liner only)" if by_name[s.name].liner else ""
            table.append(f"| {f} | loose sheet | {CUT_LOOSE}{extra}, `FRAME` (trim) | none |")
    lines += table
    lines += ["", "## Steps", ""]

    steps = []
    above = False
    for k, s in enumerate(stack):
        n, f = s.name, f"`{s.name}.dxf`"
        lc = by_name[n]
        upper = stack[k + 1] if k + 1 < len(stack) else None
        w = layer_waste(as_cut[n], fab.marks.frame_mm, fab.kerf_mm) if s.role == "panel" else None
        if s.role == "hinge":
            steps.append(f"Cut the `REGISTRATION` holes in the {s.spec.material} (`{n}`, {f}) as a loose sheet, then "
                         "laminate it on the pins as a whole sheet over the stack, without wrinkles. It is the hinge "
                         "and stays uncut inside the leaf.")
            above = True
        elif s.role == "panel" and not above:
            chips = (f" Weed the {w.chips} loose waste chips inside the leaf (the comb gaps between the teeth; the "
                     f"smallest {w.smallest_mm2:.2f} mm^2) with tweezers or a soft brush, so none is laminated in."
                     if w.chips else "")
            steps.append(f"Cut `{n}` ({f}) as a loose sheet: {n_panels} separate panels with comb edges. Leave the "
                         f"panels and the sheet around them in place on the board.{chips}")
        elif s.role == "adhesive" and lc.liner:
            steps.append(f"Cut `{n}` ({f}) as a loose sheet: `CUT` through the adhesive and its liners "
                         f"({len(lc.pieces)} pieces, one per panel), `LINER` through the top liner only "
                         f"({len(lc.liner)} liner strips, one per crease). Do not weed it: the band waste between "
                         "the pieces stays under its liner strips, which reach the pieces' edges. Peel the bottom liner, lay the sheet on the pins "
                         "onto the hinge and press, then peel the top liner everywhere except the "
                         f"{len(lc.liner)} `LINER` strips along the creases.")
        elif s.role == "adhesive" and upper is not None and upper.role == "stiffener":
            steps.append(f"Cut `{n}` ({f}) as a loose sheet: {len(lc.pieces)} adhesive pieces where the `{upper.name}` "
                         "strips are bonded, clear of their own crease bands. Weed the waste around them off the "
                         "liner, lay the sheet adhesive down on the pins onto the stack, press, and peel the liner; "
                         f"the pieces stay on the `{stack[k - 1].name}` for the strips.")
        elif s.role == "adhesive":
            steps.append(f"Cut `{n}` ({f}) as a loose sheet: {len(lc.pieces)} adhesive pieces, one per panel, clear "
                         "of every crease band. Weed it before the transfer: peel the band waste (the adhesive "
                         "between the pieces, with the sheet around them) off its liner so only the pieces stay. "
                         "Lay it adhesive down on the pins onto the panels below, press, and peel the liner.")
        elif s.role == "panel":
            protect = (f" The liner strips left on the adhesive below keep the laser off the `{hinge.name}` in the "
                       "crease bands." if any(x.liner for x in fab.nominal) else "")
            chips = f" It leaves {w.chips} waste chips in the crease bands, lying on the liner strips." if w.chips else ""
            steps.append(f"Laminate the `{n}` sheet on the pins onto the stack and cut it there ({f}, only `CUT`: "
                         f"{ON_STACK_OFF}).{protect}{chips}")
            if any(x.liner for x in fab.nominal):
                liner = next(x for x in fab.nominal if x.liner)
                lift = f"lift the {w.chips} `{n}` waste chips, then " if w.chips else ""
                steps.append(f"Weed the crease bands: {lift}peel the {len(liner.liner)} "
                             "liner strips one by one, each lengthwise along its crease from under the teeth, and "
                             f"lift the `{liner.layer.name}` band adhesive under them (already cut free of the "
                             "panel pieces), so the hinge folds freely.")
        elif s.role == "stiffener":
            tabs = sum(len(t) for t in lc.tabs)
            bonded = ("bonds through the adhesive pieces laid for them" if k > 0 and stack[k - 1].role == "adhesive"
                      else "is bonded only outside its crease band (no adhesive layer for it in the stack)")
            steps.append(f"Cut `{n}` ({f}) as a loose sheet: the perforation cuts first, then the waste slots round "
                         f"the strips ({len(lc.waste)} waste pieces; push them out). The {len(lc.pieces)} strips "
                         f"stay in the sheet by {tabs} tabs, so the sheet carries them registered.")
            steps.append(f"Lay the `{n}` sheet on the pins onto the stack: each strip lands centred on its crease "
                         f"(cuts on the crease line) and {bonded}, so it bends freely across the band. "
                         f"Press, cut the {tabs} tabs with a scalpel along the strips' edges "
                         "(`tab_snip_lines_mm` in `manifest.json`) and lift the carrier sheet off the pins.")
    steps.append(f"Cut the leaf free on the stack along the `{hinge.name}` outline ({f'`{hinge.name}.dxf`'}, only "
                 f"`CUT`: {ON_STACK_OFF}), lift it off the pins and remove the frame.")
    outline = by_name[hinge.name].pieces[0]
    for s in stack[:hinge.index]:
        if s.role != "panel":
            continue
        pieces, area = waste_under_hinge(by_name[s.name], outline)
        if pieces:
            what = "one web of waste" if pieces == 1 else f"{pieces} pieces of waste"
            steps.append(f"Turn the leaf over: the `{s.name}` sheet leaves {what} ({area:.0f} mm^2) in the crease "
                         f"bands under the `{hinge.name}`, cut free with the leaf. No adhesive holds it: lift it out "
                         "whole, so every band is bare hinge and folds freely.")
    lines += [f"{i}. {t}" for i, t in enumerate(steps, 1)]
    return "\n".join(lines) + "\n"
