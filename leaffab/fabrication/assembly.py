"""``assembly.md``: a traveler in the order a laser shop works (docs/model.md §8), after the
paper's Methods (stacked lamination, the liner of the top adhesive left on along the creases while
the top paper is cut on the stack, PET bonded last).

One board and one pin jig: every loose sheet is cut first, flat on the bare board with the pins
out; the bottom paper comes last and stays on the board; then the pins go in and the stack is
built and cut on them. Every step names the file, the laser layers to run, the face up and which
liner stays. A test cut on the stack's own test squares comes before the first cut on the stack.
Every count and area comes from the geometry as cut (:mod:`.weeding`, :mod:`.shop`), and the steps
follow the stack's roles, so another stack gets its own steps.
"""

from __future__ import annotations

import math

from leaffab.fabrication.process import ENGRAVE, KISS, LINER, THROUGH


DEPTH = {THROUGH: "through", KISS: "kiss cut", LINER: "liner only", ENGRAVE: "engrave"}


def stack_line(stack) -> str:
    return ", ".join(f"`{s.name}` ({s.spec.material}, {s.spec.thickness_mm:g} mm)" for s in stack)


def _on(names) -> str:
    return ", ".join(f"`{n}`" for n in names)


def _mm2(a: float) -> str:
    return f"{a:,.0f}" if a >= 100 else f"{a:.1f}"


class _Steps:
    def __init__(self):
        self.items: list[tuple[str, str, str]] = []  # (section, key, text)

    def add(self, section: str, key: str, text: str) -> None:
        self.items.append((section, key, text))

    def number(self, key: str) -> int:
        for i, (_, k, _) in enumerate(self.items, 1):
            if k == key:
                return i
        raise KeyError(key)


KEPT = ("liner, whole", "bottom liner, whole", "carrier sheet")
"""Weeding items that are not weeded but peeled or lifted off whole after their step's work."""


def _weed(items, layer, step, *, kept=False) -> str:
    got = [w for w in items if w.layer == layer and w.step == step and (w.what in KEPT) == kept]
    return "; ".join(f"{w.what}: {w.pieces} piece{'s' if w.pieces != 1 else ''}, {_mm2(w.area_mm2)} mm^2" for w in got)


def traveler(plan):
    """(steps as (section, key, text), weeding items) of a shop plan; the step numbers are the
    positions in the list."""
    from leaffab.fabrication.jig import ENGAGE_MM, pin_check, pin_notes
    from leaffab.fabrication.weeding import weeding_items

    fab = plan.fab
    d = fab.design
    f = d.fabrication
    stack = fab.stack
    items = weeding_items(plan)
    pins = pin_check(plan)
    sheets = {s.name: s for s in plan.sheets}
    steps = _Steps()
    pin, hole = f.pin_diameter_mm, f.pin_diameter_mm + f.pin_clearance_mm
    hinge = next(s for s in stack if s.role == "hinge")

    steps.add("jig", "jig", "Tape a flat base board (3 mm MDF or acrylic, larger than the frame) to the laser bed. It "
              "stays there, untouched, for the whole job, so the laser's frame and the pins agree.")
    board = next(s.name for s in plan.sheets if not s.process.mirrored)
    steps.add("jig", "holes", f"Cut the `REGISTRATION` layer of `{board}.dxf` through the board (any file that is "
              f"not mirrored has the same holes; run only `REGISTRATION`, with a setting that cuts the board): three "
              f"{hole:g} mm holes. The pins are {pin:g} mm "
              f"dowel pins, removable: they slide into the holes by hand, which hold them to "
              f"{f.pin_clearance_mm / 2:g} mm, so pulling and putting them back never moves them. They stand "
              f"{f.pin_height_mm:g} mm above the board (`pin_height_mm`): above all that goes on them "
              f"({pins.top_mm:.2f} mm, plus {ENGAGE_MM:g} mm to hold the last sheet), and {pins.head_gap_mm:.2f} mm below the "
              f"laser head over the lowest sheet cut while they are in ({pins.lowest_cut}, "
              f"{pins.lowest_cut_mm:.3f} mm up; `head_clearance_mm` {f.head_clearance_mm:g}). Three holes at three "
              "corners fit one way round only: a sheet that is turned over goes on only if its file is mirrored for "
              "it. Keep the pins out until a step puts them in."
              + "".join(f" NOTE: {n}." for n in pin_notes(pins)))

    # the bottom paper stays on the board, so it is the last loose sheet
    bottom = [s for s in stack if sheets[s.name].process.sheet == "panel_loose"]
    loose_order = [s for s in stack if s not in bottom] + bottom
    for s in loose_order:
        sh = sheets[s.name]
        proc = sh.process
        n, fname, mat = s.name, f"`{s.name}.dxf`", s.spec.material
        if sh.empty:
            steps.add("loose", f"loose:{n}", f"`{n}` ({fname}): nothing to cut in this design (no strips, no pieces); "
                      "leave the layer out.")
            continue
        mirror = (" The file is mirrored: cut adhesive up, it fits the pins once turned over." if proc.mirrored else "")
        discs = _weed(items, n, f"loose:{n}")
        if proc.sheet == "panel_loose":
            chips = _weed(items, n, f"loose:{n}")
            steps.add("loose", f"loose:{n}", f"Last loose sheet, `{n}` ({fname}, {mat}, {proc.face_up}): tape it flat "
                      f"on the bare board and run {_on(proc.loose)} (all through): {len(sh.parts)} panels with comb "
                      f"edges, the cuts across the crease bands' ends at the leaf's edge, and the test squares' "
                      f"{len(sh.test_parts)} panels. Leave everything where it lies (panels, band waste, the sheet "
                      f"round them): it is the bottom of the stack ({chips}). Push the three pins through its holes "
                      "into the board; from here on they stay in.")
        elif proc.sheet in ("panel_stack", "hinge"):
            steps.add("loose", f"loose:{n}", f"`{n}` ({fname}, {mat}, {proc.face_up}): run only {_on(proc.loose)} (its "
                      f"holes and its trim; {discs}). It is cut on the stack. Keep it flat.")
        elif proc.sheet == "liner_film":
            strips = next((w for w in items if w.layer == n and w.what.startswith("liner strips")), None)
            steps.add("loose", f"loose:{n}", f"`{n}` ({fname}, {mat}: adhesive between two liners), {proc.face_up}, laid "
                      f"as cut: run {_on(proc.loose)}. `KISS` cuts the top liner and the adhesive, leaving the "
                      f"bottom liner whole, along the edges of the crease bands only (not along the leaf's free "
                      f"edges, so every piece stays joined to the film round the leaf); `LINER` cuts the top liner "
                      f"only, round the {strips.pieces if strips else 0} liner strips (one per crease) and the test "
                      f"squares'. Check on a test square that the bottom liner is not cut. Keep both liners on.")
        elif proc.sheet == "transfer_tape":
            if proc.carrier:
                steps.add("loose", f"loose:{n}", f"`{n}` ({fname}, mirrored) is small: {_carrier(sh, stack)} "
                          f"{mat} patch on the marked rectangle, adhesive up, liner down, taped along its rim, and run "
                          f"only `KISS`: it cuts the adhesive only, the liner stays whole and carries the "
                          f"{len(sh.parts)} pieces ({discs}).")
            else:
                steps.add("loose", f"loose:{n}", f"`{n}` ({fname}, {mat}: a transfer tape on one liner), "
                          f"{proc.face_up}: run {_on(proc.loose)}. `KISS` cuts the adhesive only: the liner stays "
                          f"whole and carries the {len(sh.parts)} pieces and the test squares' {len(sh.test_parts)}; "
                          f"check on a test piece that the liner is not cut ({discs}).{mirror}")
        else:
            slots = _weed(items, n, f"loose:{n}")
            tabs = len(sh.snips)
            if proc.carrier:
                steps.add("loose", f"loose:{n}", f"`{n}` ({fname}, mirrored) is small: {_carrier(sh, stack)} {mat} "
                          f"patch on the marked rectangle, taped along its rim, and run only `CUT`: the perforation "
                          f"cuts first, then the waste slots round the strips; push the slots out ({slots}). The "
                          f"{len(sh.parts)} strips stay in the patch by {tabs} tabs, so the card carries them "
                          "registered.")
            else:
                steps.add("loose", f"loose:{n}", f"`{n}` ({fname}, {mat}, {proc.face_up}): run {_on(proc.loose)}: the "
                          f"perforation cuts first, then the waste slots round the strips; push them out ({slots}). "
                          f"The {len(sh.parts)} strips stay in the sheet by {tabs} tabs, so the sheet carries them "
                          "registered.")

    if sheets[stack[0].name].process.sheet != "panel_loose":
        steps.add("stack", "pins", "Put the three pins into the board's holes; from here on they stay in.")
    first_cut = next((s for s in stack if sheets[s.name].process.sheet == "panel_stack"
                      and s.index > hinge.index and not sheets[s.name].empty), hinge)
    for s in stack:
        sh = sheets[s.name]
        proc, n, fname = sh.process, s.name, f"`{s.name}.dxf`"
        if (s.index == 0 and proc.sheet == "panel_loose") or sh.empty:
            continue
        if proc.sheet == "transfer_tape":
            weed = _weed(items, n, f"transfer:{n}")
            if proc.carrier:
                steps.add("stack", f"transfer:{n}", f"`{n}`: weed the patch off its liner ({weed}), so only the "
                          f"{len(sh.parts)} pieces stay. Turn the card over (patch down) onto the pins, press the "
                          "pieces through the window onto the stack, and lift the card with the liner "
                          f"({_weed(items, n, f'transfer:{n}', kept=True)}): the pieces stay.")
            else:
                steps.add("stack", f"transfer:{n}", f"`{n}`: weed it before the transfer: peel the adhesive round "
                          f"the pieces off its liner ({weed}), so only the {len(sh.parts) + len(sh.test_parts)} "
                          "pieces stay on the whole liner. Turn the sheet over (adhesive down) onto the pins, press "
                          "it onto the stack, and peel the liner off: the pieces stay "
                          f"({_weed(items, n, f'transfer:{n}', kept=True)}).")
        elif proc.sheet == "hinge":
            steps.add("stack", f"lay:{n}", f"`{n}`: lay the film on the pins over the stack as a whole sheet, without "
                      "wrinkles, and press. It is the hinge and stays uncut inside the leaf.")
        elif proc.sheet == "liner_film":
            steps.add("stack", f"lay:{n}", f"`{n}`: peel the bottom liner off (the film holds together: its pieces are "
                      "joined to the film round the leaf along the free edges), lay it on the pins as it was cut, "
                      "adhesive down, and press. Then peel the top liner off as one sheet, leaving the liner strips "
                      f"(one per crease, and the test squares'; {_weed(items, n, f'lay:{n}')}). The strips keep the "
                      f"laser off the `{hinge.name}` in the crease bands while the paper above is cut.")
        elif proc.sheet == "panel_stack":
            steps.add("stack", f"lay:{n}", f"`{n}`: lay the sheet on the pins over the stack and press.")
            if s is first_cut:
                _test_step(steps, plan, sh, items)
            cut = _weed(items, n, f"cut:{n}")
            steps.add("stack", f"cut:{n}", f"Cut `{n}` on the stack ({fname}: run only `CUT`, through the paper; "
                      "switch off `REGISTRATION` (the pins are in those holes), `ENGRAVE`, `TEST` and `FRAME`)."
                      + (f" It leaves {cut}." if cut else ""))
            band = _weed(items, n, f"weed:{n}")
            film = next((x for x in stack if x.index == s.index - 1 and sheets[x.name].process.sheet == "liner_film"),
                        None)
            if band:
                steps.add("stack", f"weed:{n}", f"Lift the `{n}` crease-band waste out ({band}): it lies "
                          + (f"on the liner strips of `{film.name}`" if film else "in the crease bands")
                          + ", cut free along the bands' edges and across their ends at the leaf's edge, so it "
                          "comes out before the strips are peeled. Look at the second test square, cut with the "
                          "leaf: its gap strip lifts the same way.")
            if film is not None:
                steps.add("stack", "strips", f"Peel the liner strips of `{film.name}` one by one, each lengthwise "
                          f"along its crease from under the teeth ({_weed(items, film.name, 'strips')}). The band "
                          "adhesive under them is cut free of the panels' adhesive along every band edge: lift it "
                          "out (it tears off at the leaf's edge and where bands meet), so every band is bare hinge.")
        elif proc.sheet == "stiffener":
            tabs = len(sh.snips)
            glue = next((x for x in stack if x.index == s.index - 1 and x.role == "adhesive"), None)
            bonded = (f"bonds through the `{glue.name}` pieces laid for it" if glue is not None
                      else "is bonded only outside its crease band (no adhesive layer for it in the stack)")
            where = "through the window" if proc.carrier else "along the strips' edges"
            carry = "card" if proc.carrier else "carrier sheet"
            steps.add("stack", f"pet:{n}", f"`{n}`: lay the {carry} on the pins over the stack, "
                      f"{'turned over, the patch down' if proc.carrier else 'either face up'}: each strip lands centred on "
                      f"its crease (cuts on the crease line) and {bonded}, so it bends freely across the band. "
                      f"Press, cut the {tabs} tabs with a scalpel {where} (`tab_snip_lines_mm` in `manifest.json`) "
                      f"and lift the {carry} off the pins ({_weed(items, n, f'pet:{n}')}"
                      + (f"; {_weed(items, n, f'pet:{n}', kept=True)}" if proc.carrier else "") + ").")
    if first_cut is hinge:
        _test_step(steps, plan, sheets[hinge.name], items)
    steps.add("stack", "free", f"Cut the leaf free on the stack (`{hinge.name}.dxf`: run `TEST`, which cuts the two "
              f"test squares out through the stack, then `CUT`, the leaf's outline; `REGISTRATION`, `ENGRAVE` and "
              f"`FRAME` off). Lift the leaf off the pins and the sheets round it off the board "
              f"({'; '.join(f'`{w.layer}` {w.what}' for w in items if w.step == 'free')}).")
    turn = [w for w in items if w.step == "turn"]
    if turn:
        steps.add("stack", "turn", "Turn the leaf over: " + "; ".join(
            f"the `{w.layer}` {w.what} ({w.pieces} piece{'s' if w.pieces != 1 else ''}, {_mm2(w.area_mm2)} mm^2) "
            "is cut free along the bands' edges and ends and held by no adhesive" for w in turn)
            + ": lift it out with tweezers, so every band is bare hinge and folds freely.")
    return steps, items


def _carrier(sheet, stack) -> str:
    x0, y0, x1, y1 = sheet.patch.bounds
    card = next(s.spec.material for s in stack if s.role == "panel")
    return (f"it is cut from a patch of at least {x1 - x0:.0f} x {y1 - y0:.0f} mm taped on a carrier card. Tape a "
            f"frame-size sheet of card ({card}) flat on the bare board and run `REGISTRATION`, `ENGRAVE`, `WINDOW`, "
            "`FRAME` (through the card; `ENGRAVE` marks where the patch goes, `WINDOW` opens the card under it). "
            "Without moving the card, lay the")


def _test_step(steps, plan, sheet, items):
    n = sheet.name
    film = next((s for s in plan.sheets if s.process.sheet == "liner_film"), None)
    check = (f"the paper is cut through along both edges and across the ends, the `{film.name}` liner strip scored "
             f"but whole, and the `{next(s.name for s in plan.sheets if s.process.sheet == 'hinge')}` under it "
             "unmarked" if film is not None else "the paper is cut through and the layer below it unmarked")
    steps.add("stack", "test", f"Test cut, before the first cut on the stack: focus on the stack and run only `TEST` "
              f"of `{n}.dxf` (everything else off). It cuts the first test square in the label band, a piece of the "
              f"same stack. Lift its gap strip out, peel its liner strip and lift the band adhesive: {check}. If "
              "not, change the setting (`[[laser]]` in the design, or the laser program's layer) and judge the "
              "second square, which is cut with the leaf, before peeling the leaf's strips.")


def assembly_markdown(fab, *, plan=None) -> str:
    from leaffab.fabrication.peel import bond_checks, weak_bond_advice
    from leaffab.fabrication.shop import shop_plan

    plan = plan if plan is not None else shop_plan(fab)
    d = fab.design
    stack = fab.stack
    steps, items = plan.traveler
    pin = d.fabrication.pin_diameter_mm
    hole = pin + d.fabrication.pin_clearance_mm
    bands = sorted({round(h, 2) for h in fab.half_widths.values()})
    sheet_mm = d.fabrication.sheet_mm
    turned = (f" The part is turned by 90 deg on the bed so that it fits `sheet_mm` [{sheet_mm[0]:g}, {sheet_mm[1]:g}] "
              "(`rotated_deg` in `manifest.json`); every file is turned alike." if plan.placement.rotated_deg else "")
    lines = [
        f"# Assembly of {d.name}",
        "",
        f"Layers bottom to top: {stack_line(stack)}.",
        "",
        f"All files share one frame (mm) and the same three registration holes (`REGISTRATION`, {hole:g} mm for "
        f"{pin:g} mm pins); the cut contours are already compensated for a kerf of {fab.kerf_mm:g} mm.{turned} Laser "
        "layers and how deep they cut: `REGISTRATION`, `CUT`, `WINDOW` and `FRAME` through; `KISS` (orange) a kiss "
        "cut, through an adhesive and the liner on the laser's side, the liner under it left whole; `LINER` (green) "
        "through a top liner only; `TEST` (cyan) the test squares' cut on the stack; `ENGRAVE` (black) the label and "
        "a 10 mm scale square: measure it on the first sheet before going on. `FRAME` trims a loose sheet; it is last "
        "in every file. Each file lists what lies inside an outline before the outline, so run each pass in file "
        "order. The LightBurn files carry a speed, power and passes for every layer (`[[laser]]` in the design): "
        "starting points to try on the test squares, not settings.",
        f"Crease bands (teeth and gaps, no adhesive) are {', '.join(f'{b:g}' for b in bands)} mm wide on each side of "
        "the crease line; see `manifest.json` (`creases`) for every crease.",
        "",
    ]
    heads = {"jig": "## The pin jig", "loose": "## Cut the loose sheets (flat on the bare board, pins out unless "
             "a step puts them in)", "stack": "## Build and cut the stack (pins in)"}
    section = None
    for i, (sec, _key, text) in enumerate(steps.items, 1):
        if sec != section:
            if section is not None:
                lines.append("")
            if sec == "loose":
                lines += [heads[sec], "", "Every loose sheet is cut here, before anything is stacked; lift each off "
                          "when it is cut and keep it flat until its step below. The bottom paper comes last: it stays "
                          "on the board and the stack is built on it.", ""]
            else:
                lines += [heads[sec], ""]
            section = sec
        lines.append(f"{i}. {text}")
    lines += ["", "## Weeding", "",
              "Every piece of waste of every layer, from the kerf-compensated paths as they are written (the beam "
              "burns half a kerf on each side of a path; what is left falls into pieces):", "",
              "| layer | waste | pieces | area (mm^2) | comes off in step |", "| --- | --- | --- | --- | --- |"]
    for w in items:
        lines.append(f"| `{w.layer}` | {w.what} | {w.pieces} | {_mm2(w.area_mm2)} | {steps.number(w.step)} |")
    lines += ["", "## Laser layers per file", "",
              "| file | sheet, face up | mirrored | loose sheet | on the stack | depth per layer |",
              "| --- | --- | --- | --- | --- | --- |"]
    for sh in plan.sheets:
        p = sh.process
        depth = ", ".join(f"`{k}` {DEPTH[p.kinds[k]]}" for k in p.laser_layers)
        lines.append(f"| `{sh.name}.dxf` | {sh.layer.spec.material}, {p.face_up} | {'yes' if p.mirrored else 'no'} | "
                     f"{_on(p.loose) or 'none'} | {_on(p.stack) or 'none'} | {depth} |")
    checks = bond_checks(fab)
    if checks:
        peel = d.pet.bond_peel_N_per_mm
        lines += ["", "## PET bonds", "",
                  f"Each strip's crease bends it away from its rest angle and puts its spring moment M = k |rho - rest| "
                  f"on the bond pieces at the band's edges, largest at the fold angle below (the designed path between "
                  f"the stable states, with the fold margin). A piece of area A holds about P A, P the adhesive's 90 "
                  f"deg peel strength: `[pet] bond_peel_N_per_mm` = {peel:g} N/mm"
                  + (" (the default, a GUESS: enter your tape's data-sheet value)" if math.isclose(peel, 0.5) else "")
                  + " (docs/model.md §8).", "",
                  "| crease | fold angle (deg) | rest (deg) | M (N mm) | smaller bond piece (mm^2) | P A (N mm) | "
                  "margin |", "| --- | --- | --- | --- | --- | --- | --- |"]
        for c in checks:
            lines.append(f"| {c.crease} | {c.angle_deg:.1f} | {c.rest_deg:.1f} | {c.moment_Nmm:.2f} | "
                         f"{c.bond_area_mm2:.1f} | {c.capacity_Nmm:.2f} | {c.margin:.2f}"
                         f"{'' if c.holds else ' (too small: the strip may peel)'} |")
        if not all(c.holds for c in checks):
            lines += ["", f"{weak_bond_advice(peel)} (docs/model.md §8)."]
    return "\n".join(lines) + "\n"
