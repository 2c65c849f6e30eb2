"""What ``design-for`` writes (docs/model.md §11): the top K designs as commented TOML files that
``leaffab build`` takes, ``design-for.json`` and ``design-for.html``, and ``evaluated.csv`` with
every design the search evaluated."""

from __future__ import annotations

import math
from dataclasses import dataclass

from leaffab.designfor.objective import escape_end

MARGIN_TEXT = ("margin = min((h - h_trigger) / b_trigger, (h_escape - h) / b_escape), b the half of each end's band "
               "that faces h (docs/model.md §11)")


@dataclass(frozen=True)
class Query:
    """What was asked: the object, the height, the bed, the stack and the search settings."""

    mass_g: float
    radius_mm: float
    drop_height_m: float
    bed_mm: tuple[float, float]
    stack: str
    contact: dict
    """The object's contact properties, taken from the stack's [ball] (key -> value), or fitted to
    drops (``contact_source`` says which)."""
    loss_factor: float | None
    loss_source: str | None
    calibration: dict | None
    synthetic: bool = False
    contact_source: str = "the stack's [ball] values"


def _mm(v) -> str:
    return "none" if v is None else f"{v * 1000:.1f} mm"


def _band_text(lo, hi) -> str:
    return "" if lo is None or hi is None else f"{lo * 1000:.1f}-{hi * 1000:.1f} mm"


def design_entry(c, *, file: str | None, rank: int | None, winner=None) -> dict:
    """One design of ``design-for.json``: the contract's keys (file, values, h_trigger_m,
    h_escape_m, margin) and what the comparison shows."""
    r, v = c.row, c.verdict
    top, is_limit = escape_end(r)
    entry = {
        "file": file,
        "rank": rank,
        "values": {k: (list(x) if isinstance(x, tuple) else x) for k, x in c.values.items() if not k.startswith(
            ("creases.", "ball.", "fabrication.sheet_mm", "design."))},
        "h_trigger_m": r.get("h_trigger_m"),
        "h_escape_m": r.get("h_escape_m"),
        "margin": v.margin,
        "escape_search_limit_m": r.get("escape_limit_m"),
        "h_trigger_band_m": _pair(r, "h_trigger_band"),
        "h_escape_band_m": _pair(r, "h_escape_band"),
        "trigger_term": v.trigger_term,
        "escape_term": v.escape_term,
        "escape_is_search_limit": is_limit,
        "h_star_m": r.get("h_star_m"),
        "delta_E_g_J": r.get("delta_E_g_J"),
        "delta_E_r_J": r.get("delta_E_r_J"),
        "xi": r.get("xi"),
        "leaf_mass_g": r.get("leaf_mass_g"),
        "leaf_radius_mm": r.get("leaf_radius_mm"),
        "leaf_size_mm": [r.get("leaf_width_mm"), r.get("leaf_height_mm")],
        "cuts": r.get("cuts"),
        "refusal": r.get("refusal") or None,
        "fails": v.fails,
        "why_lost": None if winner is None else why_lost(c, winner),
    }
    return entry


def _pair(r, stem):
    lo, hi = r.get(stem + "_lo_m"), r.get(stem + "_hi_m")
    return None if lo is None or hi is None else [lo, hi]


def why_lost(c, winner) -> str:
    """Why ``c`` ranks below ``winner``, in a sentence."""
    v, w = c.verdict, winner.verdict
    if v.fails is not None:
        return {"the bed": f"it does not cut on the bed ({c.row.get('refusal_reason') or 'refused'})",
                "the barrier": "the drop does not trigger it (h below h_trigger)" if v.margin is not None
                else "it has no barrier to trigger (not bistable, or no drop up to 10 m triggers it)",
                "the hold": "the object escapes it (h above h_escape)"}[v.fails]
    side = "trigger" if v.trigger_term <= v.escape_term else "escape"
    end = "h_trigger" if side == "trigger" else "h_escape"
    return (f"its nearer end is {end}: the drop height is {v.margin:.3f} band half-widths from it, against "
            f"{w.margin:.3f} for the winner")


def toml_text(design, c, *, rank: int, count: int, query: Query, space, relative_to) -> str:
    """A design file ``leaffab build`` takes, with a header saying what design-for found and a
    comment on every searched value."""
    from leaffab.design import dump_design

    r, v = c.row, c.verdict
    top, is_limit = escape_end(r)
    what = (f"design {rank} of {count}" if v.fails is None
            else f"the closest design (none meets every requirement; this one fails {v.fails})")
    lines = [
        f"# leaffab design-for: {what} for an object of {query.mass_g:g} g and radius {query.radius_mm:g} mm "
        f"dropped from {query.drop_height_m * 1000:g} mm, cut on a {query.bed_mm[0]:g} x {query.bed_mm[1]:g} mm bed "
        f"with the stack of {query.stack}.",
    ]
    if r.get("h_trigger_m") is None:
        lines.append("# Capture window (drop model, docs/model.md §9): none (" + (r.get("note") or "no window") + ").")
    else:
        lines.append(
            f"# Capture window (drop model, docs/model.md §9): h_trigger {_mm(r.get('h_trigger_m'))} (band "
            f"{_band_text(r.get('h_trigger_band_lo_m'), r.get('h_trigger_band_hi_m')) or 'not computed'}), h_escape "
            + (f"{_mm(r.get('h_escape_m'))} (band {_band_text(r.get('h_escape_band_lo_m'), r.get('h_escape_band_hi_m'))})"
               if not is_limit else f"not found up to {_mm(top)} (the search limit stands in for it)") + ".")
    if v.margin is not None:
        lines.append(f"# Margin {v.margin:.2f} band half-widths ({MARGIN_TEXT}); quasi-static h* = "
                     f"{_mm(r.get('h_star_m'))}.")
    if r.get("leaf_mass_g") is not None:
        lines.append(f"# Leaf {r['leaf_mass_g']:.2f} g, {r['leaf_width_mm']:.0f} x {r['leaf_height_mm']:.0f} mm flat.")
    if not r.get("cuts"):
        lines.append("# It does not cut on the bed: " + (r.get("refusal") or "refused"))
    lines += ["# [ball] is the object: its mass and radius as given; its contact properties are "
              + query.contact_source.removesuffix(" values") + ": "
              + ", ".join(f"{k} = {val:g}" for k, val in query.contact.items()) + ".", ""]
    searched = {var.key: var for var in space.variables}
    out = []
    section = None
    for line in dump_design(design, relative_to=relative_to).splitlines():
        if line.startswith("["):
            section = line.strip("[]")
        elif " = " in line and section is not None:
            key = f"{section}.{line.split(' = ', 1)[0]}"
            if key in searched:
                line += f"  # searched: {searched[key].text()}"
            elif key in space.fixed and key.split(".")[0] in ("pattern", "pet"):
                line += "  # fixed (--fix)"
        out.append(line)
    return "\n".join(lines + out) + "\n"


def windows_figure(entries, drop_height_m: float) -> bytes:
    """Each design's window as a bar from h_trigger to h_escape, its bands shaded, the drop height
    as a line (SVG)."""
    from leaffab.plots.output import figure_bytes, new_figure

    fig = new_figure((7.0, 0.9 + 0.55 * max(1, len(entries))))
    ax = fig.subplots()
    for i, e in enumerate(entries):
        y = len(entries) - 1 - i
        ht = e["h_trigger_m"]
        if ht is None:
            continue
        top = e["h_escape_m"] if e["h_escape_m"] is not None else e["escape_search_limit_m"]
        ax.barh(y, (top - ht) * 1000, left=ht * 1000, height=0.35, color="tab:green", alpha=0.5,
                hatch=None if e["h_escape_m"] is not None else "//")
        for band in (e["h_trigger_band_m"], e["h_escape_band_m"]):
            if band:
                ax.barh(y, (band[1] - band[0]) * 1000, left=band[0] * 1000, height=0.55, color="0.3", alpha=0.35)
        ax.text(top * 1000, y, f"  {e['margin']:.2f}" if e["margin"] is not None else "", va="center", fontsize=8)
    ax.axvline(drop_height_m * 1000, color="tab:red", lw=1.5, label="drop height")
    ax.set_yticks(range(len(entries)), [e["file"] or "closest" for e in reversed(entries)], fontsize=8)
    ax.set_xlabel("drop height (mm)")
    ax.set_title("capture windows (green), bands of their ends (grey), margins at the right", fontsize=9)
    ax.legend(loc="lower right", fontsize=7)
    return figure_bytes(fig, "svg")


def html_page(doc: dict, *, pattern_svgs: dict[str, bytes]) -> str:
    """``design-for.html``: the comparison, the margin explained, the search."""
    from leaffab.report import html as H

    q = doc["object"]
    designs = doc["designs"]
    entries = designs or ([doc["closest"]] if doc.get("closest") else [])
    h_mm = doc["drop_height_m"] * 1000
    if designs:
        best = designs[0]
        top = (f"to {_mm(best['h_escape_m'])}" if not best["escape_is_search_limit"]
               else f"upwards, no escape found up to {_mm(best['escape_search_limit_m'])}")
        headline = (f"For a {q['mass_g']:g} g object of radius {q['radius_mm']:g} mm dropped from {h_mm:g} mm: "
                    f"<strong>{H.esc(best['file'])}</strong> captures it with a margin of {best['margin']:.2f} band "
                    f"half-widths (window from {_mm(best['h_trigger_m'])} {top}). "
                    f"{doc['evaluated']} designs evaluated.")
    else:
        headline = (f"No design in the search space meets every requirement: <strong>{H.esc(doc['fails_first'])}"
                    f"</strong> fails first. The closest design is written as {H.esc((doc.get('closest') or {}).get('file') or '-')}. "
                    f"{doc['evaluated']} designs evaluated.")
    rows = []
    for e in entries:
        vals = e["values"]
        rows.append([e["file"] or "-", vals.get("pattern.n_cell", "-"), _num(vals.get("pattern.L1_mm")),
                     _num(vals.get("pattern.L2_mm")), _num(vals.get("pattern.outer_length_mm")),
                     "+".join(vals.get("pet.creases", []) or []) or "-", _num(vals.get("pet.cut_length_mm")),
                     _num(vals.get("pet.gap_mm")),
                     f"{e['leaf_size_mm'][0]:.0f}x{e['leaf_size_mm'][1]:.0f}" if e["leaf_size_mm"][0] else "-",
                     f"{e['leaf_mass_g']:.2f} g" if e["leaf_mass_g"] is not None else "-",
                     _mm(e["h_star_m"]), _mm(e["h_trigger_m"]), _band_text(*(e["h_trigger_band_m"] or (None, None))),
                     _mm(e["h_escape_m"]) if not e["escape_is_search_limit"] else f"> {_mm(e['escape_search_limit_m'])}",
                     _band_text(*(e["h_escape_band_m"] or (None, None))),
                     "-" if e["margin"] is None else f"{e['margin']:.2f}"])
    body = H.table(["file", "n", "L1", "L2", "outer", "PET creases", "cut", "gap", "leaf (flat)", "leaf mass", "h*",
                    "h_trigger", "band", "h_escape", "band", "margin"], rows)
    body += ('<p class="note">Lengths in mm; h* is the quasi-static bound (docs/model.md §6); "> X" means no escape '
             "up to the search limit X.</p>")
    lost = [f"<li><strong>{H.esc(e['file'])}</strong>: {H.esc(e['why_lost'])}</li>" for e in entries if e.get("why_lost")]
    if lost:
        body += "<p>Why the runner-up designs lost:</p><ul>" + "".join(lost) + "</ul>"
    if not designs and doc.get("closest"):
        c = doc["closest"]
        body += (f"<p>The closest design fails <strong>{H.esc(c['fails'] or '-')}</strong>"
                 + (f": {H.esc(c['refusal'])}" if c.get("refusal") else "") + ".</p>")
    if entries:
        body += H.figure(windows_figure(entries, doc["drop_height_m"]),
                         "Capture windows of the designs; a hatched bar has no h_escape up to the search limit.")
    sections = [H.Section("designs", "The designs", body)]
    pics = "".join(H.figure(svg, f"{name}: the flat crease pattern") for name, svg in pattern_svgs.items())
    if pics:
        sections.append(H.Section("patterns", "Crease patterns", f'<div class="layers">{pics}</div>'))
    margin = (
        "<p>A design must cut with the stack on the bed (<em>the bed</em>), be triggered by the drop "
        "(<em>the barrier</em>: h_trigger at or below the drop height h) and keep the object (<em>the hold</em>: "
        "h below h_escape). Among those that do, the best is the one the drop height sits deepest inside, "
        "counted in units of the uncertainty of the window's ends:</p>"
        "<pre>margin = min((h - h_trigger) / b_trigger, (h_escape - h) / b_escape)</pre>"
        "<p>b_trigger and b_escape are the halves of the two ends' bands that face the drop height (the trigger band "
        "above h_trigger, the escape band below h_escape; for a symmetric band, its half-width). A margin of 2 means the "
        "drop height may move, or the window's nearer end may move towards it, by two half-widths of that end's band "
        "before the outcome changes. A margin in millimetres would favour large windows of large uncertainty; in bands it "
        "rewards the window that is both wide and well known.</p>"
        f"<p>The band of each end: {H.esc(doc['band'])}. Where no h_escape is found up to the search limit "
        "(3 h_trigger) the limit stands in for it with the trigger band's relative width: that margin is a lower bound.</p>"
        f"<p>The object: {q['mass_g']:g} g, radius {q['radius_mm']:g} mm. Its contact properties are "
        f"{H.esc(q['contact_source'])}: {H.esc(', '.join(f'{k} = {v:g}' for k, v in q['contact'].items()))}. Crease loss factor "
        f"{format(doc['loss_factor'], '.3g') if doc['loss_factor'] is not None else 'the default'} "
        f"({H.esc(doc['loss_factor_source'] or 'the model default')}).</p>")
    if doc.get("calibration_synthetic"):
        margin += ("<p><strong>The calibration comes from SYNTHETIC data</strong> (the bundled example): its numbers "
                   "stand in for a real test of your PET, and so do these windows.</p>")
    sections.append(H.Section("margin", "Requirements and margin", margin))
    s = doc["search"]
    search_rows = [[v["key"], v["values"], v["source"]] for v in s["variables"]]
    search = H.table(["searched", "values", "why"], search_rows) if search_rows else "<p>Nothing searched: every value is fixed.</p>"
    if s["fixed"]:
        search += H.table(["fixed (--fix)", "value"], [[k, str(v)] for k, v in s["fixed"].items()])
    search += (f"<p>{doc['evaluated']} designs evaluated (each once) and {doc['banded']} of them banded: a seeded Latin "
               f"hypercube of {s['samples']} (seed {s['seed']}) with the stack's own design, pattern-search "
               f"refinement from the best {s['starts']} (at most {s['max_evaluations']} evaluations), then the bands "
               "of the best distinct designs (docs/model.md §11). Requirement counts over every design evaluated: "
               + ", ".join(f"{k}: {v}" for k, v in doc["counts"].items()) + ".</p>")
    sections.append(H.Section("search", "The search", search))
    page = H.Page(title="leaffab design-for", subtitle=f"object {q['mass_g']:g} g, radius {q['radius_mm']:g} mm; drop "
                  f"{h_mm:g} mm; bed {doc['bed_mm'][0]:g} x {doc['bed_mm'][1]:g} mm; stack {doc['stack']}",
                  headline=headline, sections=tuple(sections))
    return H.render(page)


def _num(v) -> str:
    if v is None:
        return "-"
    return f"{v:g}" if isinstance(v, float) and math.isfinite(v) else str(v)
