"""``assembly.md``: stacking and cutting steps in order, after the paper's Methods (stacked
lamination, ADTA liner left on along the creases while the top paper is cut on the stack, PET
bonded last) and DESIGN-NOTES section 8."""

from __future__ import annotations


def assembly_markdown(fab) -> str:
    d = fab.design
    stack = fab.stack
    liner = {lc.layer.name for lc in fab.nominal if lc.liner}
    hinge = next(s for s in stack if s.role == "hinge")
    bands = sorted({round(h, 2) for h in fab.half_widths.values()})
    lines = [
        f"# Assembly of {d.name}",
        "",
        f"Layers bottom to top: {', '.join(f'`{s.name}` ({s.spec.material}, {s.spec.thickness_mm:g} mm)' for s in stack)}.",
        f"All files share one frame (mm) and the same three registration holes (`FRAME`); the cut contours are "
        f"already compensated for a kerf of {fab.kerf_mm:g} mm. `ENGRAVE` holds the label and a 10 mm scale "
        "square: measure it before laminating.",
        f"Crease bands (teeth and gaps, no adhesive) are {', '.join(f'{b:g}' for b in bands)} mm wide on each side of "
        "the crease line; see `manifest.json` (`creases`) for every crease.",
        "",
        "## Steps",
        "",
    ]
    steps = ["Cut the `FRAME` holes in every sheet first and set the 3 mm registration pins through them; "
             "every later sheet goes onto the same pins."]
    above = False
    for s in stack:
        n, f = s.name, f"`{s.name}.dxf`"
        if s.role == "hinge":
            steps.append(f"Laminate the {s.spec.material} (`{n}`) as a whole sheet over the stack, without wrinkles; "
                         f"it is the hinge and stays uncut inside the leaf ({f} is its final outline).")
            above = True
        elif s.role == "panel" and not above:
            steps.append(f"Cut `{n}` ({f}, `CUT`): {len(fab.pattern.faces)} separate panels with comb edges; "
                         "leave them in their sheet on the pins.")
        elif s.role == "adhesive" and s.name in liner:
            steps.append(f"Cut `{n}` ({f}): the `CUT` pieces through adhesive and liner, the `LINER` strips through "
                         "the top liner only. Lay it on the hinge, then peel its top liner everywhere except the "
                         "`LINER` strips along the creases.")
        elif s.role == "adhesive" and any(a.role == "stiffener" and a.index == s.index + 1 for a in stack):
            steps.append(f"Cut `{n}` ({f}): the PET strips' own adhesive, two pieces per strip, one each side of its "
                         "crease and outside that crease's band; transfer them onto the top paper on the pins.")
        elif s.role == "adhesive":
            steps.append(f"Cut `{n}` ({f}): one adhesive piece per panel, clear of every crease band. Transfer it "
                         "onto the panels below on the pins and press.")
        elif s.role == "panel":
            protect = (" The liner strips left on the adhesive below keep the laser off the "
                       f"`{hinge.name}` in the crease bands." if liner else "")
            steps.append(f"Laminate the `{n}` sheet on the stack and cut it there ({f}, `CUT`).{protect}")
            if liner:
                steps.append("Peel the liner strips, and the adhesive under them, out of every crease band so the "
                             "hinge folds freely.")
        elif s.role == "stiffener":
            steps.append(f"Cut `{n}` ({f}): one strip per PET crease with its perforation cuts. Centre each strip "
                         "on its crease (cuts on the crease line) onto its two adhesive pieces, so it "
                         "bends freely across the band between them.")
    steps.append(f"Cut the leaf free along the `{hinge.name}` outline and remove the frame.")
    lines += [f"{i}. {t}" for i, t in enumerate(steps, 1)]
    return "\n".join(lines) + "\n"
