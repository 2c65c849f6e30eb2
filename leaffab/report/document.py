"""Assemble the report: every number and figure of one design in one HTML page, and the
same numbers in a JSON sidecar.

The report only reads results from the pipeline's modules; it computes nothing of its own except
layout.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import math
import platform
from dataclasses import dataclass
from pathlib import Path

from leaffab import __version__
from leaffab.design import Design, dump_design
from leaffab.progress import silent, within
from leaffab.report import html as H

PACKAGES = ("numpy", "scipy", "shapely", "ezdxf", "svgwrite", "matplotlib")


@dataclass(frozen=True)
class ReportResult:
    html: str
    data: dict


def _sha256(path: Path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def versions() -> dict:
    out = {"leaffab": __version__, "python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


def _mm(h_m: float) -> str:
    return f"{h_m * 1000:.1f} mm"


def _mJ(e_J: float | None) -> str:
    return "—" if e_J is None else f"{e_J * 1000:.3f} mJ"


def _barrier_source(pred) -> str:
    """Which path sets the trigger barrier, with the other beside it (docs/model.md §4a)."""
    if pred.barrier_path == "min_path":
        return f"lowest path over all rigid motions; uniform path {_mJ(pred.uniform_barrier_J)}"
    if pred.min_path_barrier_J is None:
        return "uniform path"
    return f"uniform path; lowest over all rigid motions {_mJ(pred.min_path_barrier_J)}"


def _headline(pred, drops, calibration, not_bistable, window=None, synthetic=False) -> tuple[str, dict | None]:
    """The report's one sentence: the drop-height range to use (docs/model.md §9) with h* beside it."""
    from leaffab.prediction.drops import agreement
    from leaffab.prediction.threshold import interval_covers

    if pred is None:
        return (f"No drop triggers this design's grasp: {H.esc(not_bistable)}", None)
    lo, hi = pred.threshold_height_interval_m
    flag = (" <strong>The calibration comes from SYNTHETIC data</strong>: these numbers show the method, not a "
            "measured leaf." if synthetic else "")
    if window is not None and window.get("h_trigger_m") is not None:
        ht, he = window["h_trigger_m"], window["h_escape_m"]
        band = window.get("h_trigger_band_m")
        text = (f"A <strong>{pred.ball_mass_g:g} g</strong> ball dropped onto the leaf <strong>triggers the grasp from "
                f"{_mm(ht)}</strong>" + (f" (band {_mm(band[0])} to {_mm(band[1])})" if band else "")
                + (f" and <strong>is held up to {_mm(he)}</strong>" if he is not None else
                   f" and <strong>is held up to at least {_mm(window['escape_search_limit_m'])}</strong> (no drop up "
                   "to the search limit escapes; the model is axisymmetric and cannot show a ball leaving sideways)")
                + f" (drop model, docs/model.md §9). The quasi-static bound is h* = {_mm(pred.threshold_height_m)} "
                f"(95 % interval {_mm(lo)} to {_mm(hi)}: {interval_covers(calibration)}): the "
                f"energy barrier alone, dE_g = {_mJ(pred.delta_E_g_J)} "
                f"({_barrier_source(pred)}); dE_r = {_mJ(pred.delta_E_r_J)}, xi = {pred.xi:+.3f}." + flag)
    else:
        text = (f"A <strong>{pred.ball_mass_g:g} g</strong> ball dropped from at least "
                f"<strong>h* = {_mm(pred.threshold_height_m)}</strong> triggers the grasp "
                f"(95 % interval {_mm(lo)} to {_mm(hi)}: {interval_covers(calibration)}"
                + f"). Barrier to trigger dE_g = {_mJ(pred.delta_E_g_J)} ({_barrier_source(pred)}), to release "
                f"dE_r = {_mJ(pred.delta_E_r_J)}, xi = {pred.xi:+.3f}." + flag)
    if not drops:
        return text, None
    agree, total = agreement(drops, pred.threshold_height_m)
    return text + f" {agree} of {total} drop trials agree with the prediction.", {"agree": agree, "trials": total}


def _design_section(design, used) -> H.Section:
    p = design.pattern
    rows = [["cells n", p.n_cell], ["L1 (inner main crease)", f"{p.L1_mm:g} mm"], ["L2 (sub, boundary)", f"{p.L2_mm:g} mm"],
            ["outer main crease", f"{p.outer_length_mm:g} mm"], ["central angle alpha", f"{math.degrees(p.alpha_rad):.3f} deg"]]
    for c in ("main", "sub", "boundary"):
        cs = used.creases[c]
        k = f"{cs.kappa:g} N*mm/rad" if cs.kappa is not None else f"{cs.kappa_per_width:.4g} N*mm/rad/mm"
        rest = "Miura vertex" if cs.rest_angle_deg is None else f"{cs.rest_angle_deg:.2f} deg"
        rows.append([f"[creases.{c}]", f"{k}, rest {rest}"])
    pet = design.pet
    rows.append(["PET creases", ", ".join(pet.creases) or "none"])
    rows.append(["PET cuts", f"{pet.cut_length_mm:g} mm cuts, {pet.gap_mm:g} mm gaps, clearance {pet.clearance_mm:g} mm"])
    rows.append(["ball", f"{design.ball.mass_g:g} g, radius {design.ball.radius_mm:g} mm"])
    body = (f"<p>{H.esc(design.description)}</p>" if design.description else "") + H.table(["parameter", "value"], rows)
    body += f"<details><summary>Full design file as used</summary><pre>{H.esc(dump_design(used, relative_to=design.source.parent if design.source else None))}</pre></details>"
    return H.Section("design", "Design", body)


def _pattern_section(design) -> H.Section:
    from leaffab.pattern import pattern_for
    from leaffab.pattern.plot import crease_pattern_figure
    from leaffab.plots.output import figure_bytes

    fig = crease_pattern_figure(pattern_for(design), title=f"{design.name}: crease pattern")
    return H.Section("pattern", "Crease pattern", H.figure(
        figure_bytes(fig), "Flat crease pattern (mm): valley creases blue, mountain red, boundary creases dashed; "
        "cells numbered counter-clockwise from +x."))


PREVIEW_PX_PER_MM = 4.0
"""Scale of a layer's full-size view in the report (open the layer's *full sheet* and scroll)."""

DETAIL_MIN_MM = 24.0
"""Smallest side of a layer's detail square."""


def _detail_window(fab) -> tuple[float, float, float, float]:
    """The square every layer's detail shows (the same window in each layer, so the stack can be
    read layer by layer): round the first stiffener strip when the design has one, else round the
    middle of the leaf; wide enough for a strip and its crease band."""
    from shapely.ops import unary_union

    every = [p for lc in fab.nominal for p in (lc.pieces or lc.waste)]
    x0, y0, x1, y1 = unary_union(every).bounds
    strips = [lc.pieces[0] for lc in fab.nominal if lc.layer.role == "stiffener" and lc.pieces]
    if strips:
        sx0, sy0, sx1, sy1 = strips[0].bounds
        cx, cy, side = (sx0 + sx1) / 2, (sy0 + sy1) / 2, max(sx1 - sx0, sy1 - sy0) + 6.0
    else:
        cx, cy, side = (x0 + x1) / 2, (y0 + y1) / 2, 0.3 * min(x1 - x0, y1 - y0)
    side = max(side, DETAIL_MIN_MM)
    return (cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2)


def _cropped(drawing, window, *, stroke_px: float, width_px: float, mark=None) -> bytes:
    """``drawing`` shown over ``window`` only, its lines ``stroke_px`` wide when the picture is
    ``width_px`` wide (a hairline of the cut file would vanish at that scale), ``mark`` a rectangle
    drawn round another window."""
    from dataclasses import replace

    from leaffab.drawing import DrawingLayer, Polyline
    from leaffab.writers.svg import render_svg

    layers = drawing.layers
    if mark is not None:
        a, b, c, d = mark
        layers = layers + (DrawingLayer("DETAIL", (128, 128, 128),
                                        (Polyline(((a, b), (c, b), (c, d), (a, d))),)),)
    w = window[2] - window[0]
    return render_svg(replace(drawing, bounds_mm=tuple(window), layers=layers), stroke_mm=stroke_px * w / width_px)


def _layer_preview(fab, lc, layer: dict, detail) -> str:
    """One layer: its pieces (cropped to them, the detail window outlined in grey), the detail
    window enlarged beside them, and the whole sheet at :data:`PREVIEW_PX_PER_MM` to scroll."""
    from shapely.ops import unary_union

    from leaffab.fabrication.layout import layer_drawing
    from leaffab.writers.svg import render_svg

    drawing = layer_drawing(fab, lc, label=layer["name"])
    parts = list(lc.pieces or lc.waste)
    px0, py0, px1, py1 = unary_union(parts).bounds if parts else drawing.bounds_mm
    pad = 0.04 * max(px1 - px0, py1 - py0)
    overview = (px0 - pad, py0 - pad, px1 + pad, py1 + pad)
    side = detail[2] - detail[0]
    over = _cropped(drawing, overview, stroke_px=1.0, width_px=300, mark=detail)
    zoom = _cropped(drawing, detail, stroke_px=1.2, width_px=300)
    full_w = drawing.size_mm[0] * PREVIEW_PX_PER_MM
    full = render_svg(drawing, stroke_mm=1.0 / PREVIEW_PX_PER_MM)
    caption = (f"{layer['name']}: {layer['material']}, {layer['thickness_mm']:g} mm, {layer['role']}, "
               f"{layer['pieces']} piece(s). Left: the layer's parts; right: the grey {side:.0f} mm square, "
               "enlarged.")
    return (f'<figure class="layer" data-layer="{H.esc(layer["name"])}"><div class="layer-detail">'
            f'<img class="overview" src="{H.data_uri(over)}" alt="{H.esc(layer["name"])}: its parts">'
            f'<img class="detail" data-window-mm="{side:.6g}" src="{H.data_uri(zoom)}" '
            f'alt="{H.esc(layer["name"])}: the {side:.0f} mm detail square">'
            f"</div><figcaption>{H.esc(caption)}</figcaption>"
            f'<details class="zoom"><summary>the whole sheet at full size ({PREVIEW_PX_PER_MM:g} px per mm; '
            f'scroll inside)</summary><div class="canvas"><img src="{H.data_uri(full)}" '
            f'style="--zoom-width:{full_w:.0f}px" alt="{H.esc(layer["name"])}: the whole sheet"></div></details>'
            "</figure>")


def _layers_section(fab, manifest) -> H.Section:
    detail = _detail_window(fab)
    previews = [_layer_preview(fab, lc, layer, detail) for lc, layer in zip(fab.nominal, manifest["layers"])]
    body = ("<p>Designed (uncompensated) geometry of every layer, bottom to top; the cut files carry the kerf "
            f"compensation ({fab.kerf_mm:g} mm kerf). Red: cut, magenta: registration holes, blue: sheet frame, black: engrave, "
            "green: liner; the grey square is the same window in every layer, shown enlarged beside it.</p>")
    body += f'<div class="layers">{"".join(previews)}</div>'
    body += H.table(["layer", "material", "thickness", "role", "pieces", "files"],
                    [[l["name"], l["material"], f"{l['thickness_mm']:g} mm", l["role"], l["pieces"], ", ".join(l["files"])]
                     for l in manifest["layers"]])
    if manifest.get("pet_creases"):
        body += "<h3>PET creases</h3>" + H.table(
            ["crease", "covered length", "cuts", "effective width"],
            [[c["crease"], f"{c['covered_length_mm']:.3f} mm", c["cuts"], f"{c['w_eff_mm']:.3f} mm"] for c in manifest["pet_creases"]])
    return H.Section("layers", "Laser-cut layers", body)


def _space_section(design, progress, grid: int) -> tuple[H.Section, dict]:
    """Where this design family cuts: ``leaffab cut`` tried on a grid of (L1, L2) for the design's n
    with its own stack and settings."""
    from leaffab.asbuilt.design_space import cut_map, larger_bed_rate, success_rate
    from leaffab.report.space_figure import space_figure

    points = cut_map(design, points=grid, progress=within(progress, "report"))
    p = design.pattern
    svg = space_figure(points, n=p.n_cell, L1_mm=p.L1_mm, L2_mm=p.L2_mm)
    rate, larger = success_rate(points), larger_bed_rate(points)
    bed = design.fabrication.sheet_mm
    body = (f"<p><code>leaffab cut</code> tried on a {grid} x {grid} grid of L1 = 40 to 150 mm and L2/L1 = 0.25 to 0.7 for "
            f"n = {p.n_cell}, with this design's layers and fabrication settings: {100 * rate:.0f} % of them cut on "
            f"its bed ({bed[0]:g} x {bed[1]:g} mm, as drawn or turned by 90 deg), {100 * larger:.0f} % more only on "
            "a larger bed. A refused design is refused for a physical reason, which "
            "<code>leaffab cut</code> names together with a change that makes it cut.</p>")
    body += H.figure(svg, f"Designs that cut on this bed (green), on a larger bed only (amber), and the reason for "
                     f"those that do not; the star is {design.name}.")
    refused = [q for q in points if not q.cuts]
    if refused:
        body += H.table(["L1", "L2", "reason"], [[f"{q.L1_mm:g} mm", f"{q.L2_mm:g} mm", q.reason] for q in refused])
    data = {"n_cell": p.n_cell, "grid_points": grid, "success_rate": rate, "larger_bed_rate": larger,
            "sheet_mm": list(bed),
            "points": [{"L1_mm": q.L1_mm, "L2_mm": q.L2_mm, "cuts": q.cuts, "cuts_on_larger_bed": q.cuts_on_larger_bed,
                        "reason": q.reason} for q in points]}
    return H.Section("design-space", "Where it can be made", body), data


def _calibration_section(calibration, calibration_result, figure_svg: bytes | None = None) -> tuple[H.Section, dict | None]:
    if calibration_result is not None:
        from leaffab.calibration.plot import calibration_figure

        cal = calibration_result.to_json_dict()
        body = H.table(["quantity", "value"], [
            ["kappa per width", f"{cal['kappa_per_width']['value']:.4f} ± {cal['kappa_per_width']['stderr']:.4f} N*mm/rad/mm"],
            ["rest angle", f"{cal['rest_angle']['value']:.2f} ± {cal['rest_angle']['stderr']:.2f} deg"],
            ["stiffness k", f"{cal['stiffness_Nmm_per_rad']:.4g} N*mm/rad over {cal['sample_width_mm']:g} mm"],
            ["cycle used", f"{cal['cycle_used']} of {cal['cycles_found']}"],
            ["points fitted, R^2", f"{cal['points_fitted']}, {cal['r_squared']:.5f}"],
            ["source", f"{cal['source']['file']} (sha256 {cal['source']['sha256'][:16]}…)"],
        ])
        if cal["warnings"]:
            body += "<ul>" + "".join(f"<li>{H.esc(w)}</li>" for w in cal["warnings"]) + "</ul>"
        svg = figure_svg if figure_svg is not None else calibration_figure(calibration_result, fmt="svg")
        body += H.figure(svg,
                         "Moment against fold angle for every cycle (older cycles fainter), the last loading branch "
                         "and its fitted spring; right: stiffness and rest angle per cycle.")
        return H.Section("calibration", "Crease calibration", body), cal
    if calibration is not None:
        body = H.table(["quantity", "value"], [
            ["kappa per width", f"{calibration.kappa_per_width:.4f} ± {calibration.kappa_per_width_stderr:.4f} N*mm/rad/mm"],
            ["rest angle", f"{calibration.rest_angle_deg:.2f} ± {calibration.rest_angle_stderr_deg:.2f} deg"],
            ["source", calibration.source]])
        return H.Section("calibration", "Crease calibration", body), calibration.to_json_dict()
    body = "<p>No calibration: the PET creases use the design's own stiffness and rest angle.</p>"
    return H.Section("calibration", "Crease calibration", body), None


def _landscape_section(design, used, ab, pred=None) -> tuple[H.Section, dict]:
    from leaffab.asbuilt import landscape
    from leaffab.plots.landscape import landscape_figure
    from leaffab.plots.output import figure_bytes

    ls = landscape(used, as_built=ab)
    states = [[m.phase, f"{m.psi_deg:.3f} deg", _mJ(m.energy_J), "yes" if m.at_branch_end else ""] for m in ls.minima]
    if ls.peak is not None:
        states.append(["peak (barrier)", f"{ls.peak.psi_deg:.3f} deg", _mJ(ls.peak.energy_J), ""])
    body = H.figure(figure_bytes(landscape_figure(ls, title=f"{design.name}: energy along the uniform path")),
                    "Crease energy along the uniform grasping path (psi < 0 open, 0 flat, psi > 0 closed).")
    body += H.table(["state", "psi", "energy", "at branch end"], states)
    body += H.table(["quantity", "value"], [["dE_g (trigger)", _mJ(ls.delta_E_g_J)], ["dE_r (release)", _mJ(ls.delta_E_r_J)],
                                            ["xi", "—" if ls.xi is None else f"{ls.xi:+.4f}"], ["stable states", ls.stable_states]])
    data = {k: v for k, v in ls.as_json().items() if k != "path"}
    if pred is not None and pred.min_path_barrier_J is not None:
        body += H.table(["barrier to trigger", "value"], [
            ["uniform path (dE_g above)", _mJ(pred.uniform_barrier_J)],
            ["lowest over all rigid motions", f"{_mJ(pred.min_path_barrier_J)}, peak at psi = {pred.min_path_psi_deg:.3f} deg"
             + ("" if pred.min_path_converged else " (search not converged)")],
            ["used for h*", "the lowest path" if pred.barrier_path == "min_path" else "the uniform path"]])
        body += ("<p>The open and closed states are points of a (2n - 3)-dimensional space of rigid motions; a "
                 "climbing-image string searches it for the path with the lowest peak. Every path between the phases "
                 "passes the flat state, so no barrier is below E_flat - E_open (docs/model.md §4a).</p>")
        data.update(min_path_barrier_J=pred.min_path_barrier_J, min_path_psi_deg=pred.min_path_psi_deg)
    return H.Section("landscape", "Energy landscape", body), data


def _threshold_section(design, pred, calibration, drops, progress, window=None, ab=None) -> tuple[H.Section, dict | None]:
    import numpy as np

    from leaffab.prediction.design_pet import design_pet_values
    from leaffab.prediction.egap import egap_map
    from leaffab.prediction.threshold import interval_covers
    from leaffab.report.figures import egap_figure

    lo, hi = pred.threshold_height_interval_m
    body = H.table(["quantity", "value"], [
        ["threshold drop height h*", _mm(pred.threshold_height_m)], ["95 % interval", f"{_mm(lo)} to {_mm(hi)}"],
        ["ball mass", f"{pred.ball_mass_g:g} g"],
        ["PET effective widths", ", ".join(f"{w:.3f} mm" for w in pred.pet_w_eff_mm) or "none"]])
    body += ("<p>h* = dE_g / (m g), g = 9.80665 m/s²: the ball reaches the plate level exactly when the leaf passes "
             "the flat state, so all of m g h is available at the barrier (docs/model.md §6). The 95 % interval: "
             f"{H.esc(interval_covers(calibration))}.</p>")
    if not design.pet.creases:
        return H.Section("threshold", "Drop threshold", body), None
    progress("report: E_Gap map")
    cal_for_map = calibration if calibration is not None else design_pet_values(design)
    ends = (window or {}).get("h_trigger_m"), (window or {}).get("h_escape_m")
    top = max(0.8, 1.5 * pred.threshold_height_m, *(d.height_mm / 1000 * 1.1 for d in drops),
              *(1.1 * h for h in ends if h is not None))
    m = egap_map(design, calibration, height_m=np.linspace(0.0, top, 121), as_built=ab)
    body += H.figure(egap_figure(m, design_rest_deg=cal_for_map.rest_angle_deg,
                                 design_threshold_m=pred.threshold_height_m, drops=drops,
                                 window_m=ends if window is not None else None),
                     "E_Gap over drop height and PET rest angle (paper Fig 4c); the dashed line E_Gap = 0 is the "
                     "trigger threshold. Drop trials: cross no trigger, circle grasp, triangle triggered but not held.")
    egap = {"rest_angle_deg": m.rest_angle_deg.tolist(),
            "threshold_height_m": [None if not math.isfinite(x) else x for x in m.threshold_height_m]}
    return H.Section("threshold", "Drop threshold", body), egap


PAPER_DROP_MM = 360.0
"""The paper's one recorded drop of the prototype: 360 mm, grasped."""


def _window_section(window: dict) -> H.Section:
    """The simulated capture window (``leaffab window``; docs/model.md §9), its band, the inputs it
    rests on, and for the paper's prototype where the paper's recorded drop falls."""

    def mm(v):
        return "none up to the search limit" if v is None else _mm(v)

    def band(key):
        b = window.get(key)
        if b is None:
            return "not computed (leaffab window --band)"
        lo, hi = b
        return f"{mm(lo) if lo is not None else '—'} to {mm(hi) if hi is not None else 'beyond the search limit'}"

    ht, he = window["h_trigger_m"], window["h_escape_m"]
    rows = [["h_trigger (lowest height that triggers)", mm(ht), band("h_trigger_band_m")],
            ["h_escape (lowest above it that is not held)", mm(he), band("h_escape_band_m")],
            ["quasi-static threshold h* (predict)", _mm(window["h_star_m"]), "—"]]
    body = H.table(["quantity", "simulated", "band"], rows)
    if "band_covers" in window:
        body += f"<p>The band covers {H.esc(window['band_covers'])}</p>"
    if window.get("calibration_synthetic"):
        body += ("<p><strong>The calibration comes from SYNTHETIC data</strong> (the bundled example): its loss "
                 "factor is made up, so the band uses the guessed range for it.</p>")
    paper = window.get("paper")
    if paper is not None:
        body += f"<h3>The paper's drop</h3><p>The paper's prototype grasped the ball from {PAPER_DROP_MM:g} mm: {H.esc(paper['verdict'])}.</p>"
        if "solutions" not in paper and ht is not None and PAPER_DROP_MM < ht * 1000:
            body += ("<p><code>leaffab report --band</code> adds the band and solves, for every input that could explain "
                     "the difference (the drop model's and the crease's), for the value it alone would need for a 360 mm "
                     "drop to trigger.</p>")
        if paper.get("solutions"):
            body += ("<p>Each input alone, everything else as it stands, would have to take this value for a 360 mm "
                     "drop to trigger (no default was moved):</p>")
            body += H.table(["input", "now", "value for 360 mm to trigger", "plausible range", "inside it?"],
                            [_paper_row(r) for r in paper["solutions"]])
        if paper.get("conclusion"):
            body += f"<p>{H.esc(paper['conclusion'])}</p>"
        if paper.get("escape"):
            body += f"<p>{H.esc(paper['escape'])}</p>"
    body += (f"<p>Leaf mass {window['leaf_mass_g']:.2f} g, crease loss factor {window['loss_factor']:.3g} "
             f"({H.esc(window['loss_factor_source'])}).</p>")
    body += H.table(["input", "value", "range", "source"],
                    [[r["input"], f"{r['value']:.4g}", ("—" if "range" not in r else f"{r['range'][0]:.4g} to {r['range'][1]:.4g}"),
                      r["source"]] for r in window.get("inputs", [])])
    if window["sensitivity"]:
        body += H.table(["input", "change", "h_trigger", "h_escape"],
                        [[r["input"], r["change"], mm(r["h_trigger_m"]), mm(r["h_escape_m"])] for r in window["sensitivity"]])
    body += H.table(["height", "outcome"], [[_mm(r["height_m"]), r["outcome"]] for r in window["sweep"]])
    return H.Section("window", "Capture window (drop simulation)", body)


def _paper_row(r: dict) -> list[str]:
    """One row of the paper's-drop table (:func:`leaffab.dynamics.paper.solve_for_paper`)."""
    unit = f" {r['unit']}" if r.get("unit") else ""
    if r["needed"] is None:
        searched = r.get("searched")
        needed = "none" + (f" in {searched[0]:.3g}-{searched[1]:.3g}{unit}" if searched else "")
    else:
        needed = f"{r['needed']:.3g}{unit} ({'or less' if r['triggers_when'] == 'below' else 'or more'})"
        if "standard_errors" in r:
            needed += f", {r['standard_errors']:+.0f} standard errors"
        if r.get("cuts"):
            c = r["cuts"]
            needed += f": {c['count']} cuts per crease, gap at most {c['gap_max_mm']:.2f} mm"
    rng = r.get("plausible_range")
    plausible = "—" if rng is None else f"{rng[0]:.3g}-{rng[1]:.3g}{unit}: {r['range_covers']}"
    inside = {True: "yes", False: "no", None: "—"}[r.get("inside_range")]
    return [r["label"], f"{r['default']:.3g}{unit}", needed, plausible, inside]


def _tuning_section(design, calibration) -> tuple[H.Section, list]:
    """The reachable trigger heights over the PET gap; every gap is a laminate of its own
    (:func:`leaffab.prediction.tuning.gap_options`)."""
    from leaffab.prediction.tuning import gap_options
    from leaffab.report.figures import tuning_figure

    options = gap_options(design, calibration)

    data = [o.to_json_dict() for o in options]
    current = [o.gap_range_mm[0] < design.pet.gap_mm <= o.gap_range_mm[1] for o in options]
    body = ("<p>The cut count per strip is a whole number, so the reachable trigger heights are discrete: each row "
            "is one cut count and the range of gaps that gives it. The highlighted row is this design. "
            "<code>leaffab tune DESIGN --target-height M</code> picks the row nearest a target.</p>")
    body += H.figure(tuning_figure(options, current_gap_mm=design.pet.gap_mm, cut_length_mm=design.pet.cut_length_mm),
                     "Trigger height against the PET gap between cuts.")
    body += H.table(["gap", "gives the same cuts for gaps in", "cuts per PET crease", "h*"],
                    [[f"{o.gap_mm:g} mm", f"({o.gap_range_mm[0]:.3f}, " + (f"{o.gap_range_mm[1]:.3f}] mm" if math.isfinite(o.gap_range_mm[1]) else "∞)"),
                      ", ".join(map(str, sorted(set(o.cuts)))), _mm(o.threshold_height_m)] for o in options],
                    classes=["current" if c else "" for c in current])
    return H.Section("tuning", "PET gap tuning", body), data


def _provenance_section(design, calibration, calibration_result, drops_path, versions_: dict,
                        drops_fit_path=None) -> tuple[H.Section, list]:
    inputs = []
    if design.source is not None:
        inputs.append({"role": "design", "file": str(design.source), "sha256": _sha256(design.source)})
    if calibration_result is not None:
        src = calibration_result.to_json_dict()["source"]
        inputs.append({"role": "calibration data", "file": src["file"], "sha256": src["sha256"]})
    elif calibration is not None:
        inputs.append({"role": "calibration", "file": calibration.source, "sha256": None})
    if drops_path:
        inputs.append({"role": "drop tests", "file": str(drops_path), "sha256": _sha256(drops_path)})
    if drops_fit_path is not None:
        inputs.append({"role": "drops fit", "file": str(drops_fit_path), "sha256": _sha256(drops_fit_path)})
    body = H.table(["input", "file", "sha256"], [[i["role"], i["file"], i["sha256"] or "—"] for i in inputs],
                   hash_columns=(1, 2))
    body += H.table(["software", "version"], [[k, v or "not installed"] for k, v in versions_.items()])
    return H.Section("provenance", "Versions and inputs", body), inputs


def make_report(design: Design, *, calibration=None, calibration_result=None, drops=(), drops_path=None,
                fabrication=None, progress=silent, window: dict | None = None,
                as_built=None, space_grid: int | None = None, calibration_svg: bytes | None = None,
                shop=None, drops_fit=None) -> ReportResult:
    """Build the report for ``design``.

    Parameters
    ----------
    calibration
        :class:`~leaffab.prediction.calibrated.CalibrationValues` applied to the PET creases, or None
        for the design's own values.
    calibration_result
        The full :class:`~leaffab.calibration.CalibrationResult` when the calibration came from a
        test file (for its figure and table); None otherwise.
    drops
        Drop-test results to plot and count.
    fabrication
        A :class:`~leaffab.fabrication.cutset.Fabrication` for the layer previews and assembly; built
        here when None.
    as_built
        The design's :class:`~leaffab.asbuilt.AsBuilt` (solved here when None). A design leaffab
        cannot cut gets a report all the same, which says so in its headline and in place of the
        layers, since every number in it rests on the upper-bound covered length.
    calibration_svg
        The calibration figure already rendered (``build`` writes it as calibration.svg), or None.
    shop
        The :func:`~leaffab.fabrication.shop.shop_plan` of ``fabrication`` when the caller has made
        it (``build``, for its cut files); made here once otherwise, for the manifest and assembly.
    space_grid
        Points per axis of the design-space map
        (:func:`leaffab.asbuilt.design_space.grid_points`: default from the environment, else 5).
    window
        The ``leaffab window --json`` document (:mod:`leaffab.dynamics.answer`), or None to leave the
        capture window out; its ends go in the headline and in ``prediction`` of the JSON.
    drops_fit
        A :class:`~leaffab.dropfit.use.DropsFit` whose values ``design`` (and ``window``) already
        use: adds its section (docs/model.md §10) and labels the report's results as using it.

    A design that is not bistable has no threshold: the report says so and leaves out the
    threshold, E_Gap and tuning sections.
    """
    from leaffab.asbuilt import fabricate, solve
    from leaffab.fabrication.assembly import assembly_markdown
    from leaffab.fabrication.manifest import manifest_dict
    from leaffab.fabrication.refusal import Refusal
    from leaffab.prediction.calibrated import apply_calibration
    from leaffab.prediction.threshold import NotBistableError, predict

    data: dict = {"design": design.name, "versions": versions()}
    used = design if calibration is None else apply_calibration(design, calibration)
    ab = solve(design) if as_built is None else as_built
    fab, refused = fabrication, None
    if fab is None:
        progress("report: layers")
        try:
            fab = fabricate(design, as_built=ab)
        except Refusal as exc:
            refused = str(exc)
    notes = list(ab.notes)
    if refused is not None and ab.cuttable:
        notes.append(f"leaffab cut refuses this design ({refused}), so no leaf can be made: every number here is "
                     "that of a laminate that is not cut")
    data["as_built"] = {**ab.as_json(), "notes": notes}

    progress("report: prediction")
    try:
        pred, not_bistable = predict(design, calibration, as_built=ab), None
    except NotBistableError as exc:
        pred, not_bistable = None, str(exc)
    data["prediction"] = None if pred is None else pred.to_json_dict()
    synthetic = bool(window and window.get("calibration_synthetic"))
    if pred is not None and window is not None:
        from leaffab.dynamics.answer import answer_keys

        data["prediction"].update(answer_keys(window))
    if window is not None:
        from leaffab.dynamics.answer import answer_keys

        # the drop answer also at the top of report.json, where predict --json has it
        data.update(answer_keys(window))
    headline, agreement = _headline(pred, drops, calibration, not_bistable, window, synthetic)
    if notes:
        headline += "".join(f" <strong>Note:</strong> {H.esc(n)}." for n in notes)
    if agreement is not None:
        data["drops"] = {**agreement, "file": str(drops_path) if drops_path else None}

    sections = [_design_section(design, used)]
    progress("report: crease pattern")
    sections.append(_pattern_section(design))
    if fab is not None:
        if shop is None:
            from leaffab.fabrication.shop import shop_plan

            shop = shop_plan(fab)
        data["manifest"] = manifest_dict(fab, plan=shop)
        sections.append(_layers_section(fab, data["manifest"]))
    else:
        data["manifest"] = None
        sections.append(H.Section("layers", "Laser-cut layers", f"<p>{H.esc(notes[0])}.</p>"))
    from leaffab.asbuilt.design_space import grid_points

    section, data["design_space"] = _space_section(design, progress, grid_points(space_grid))
    sections.append(section)
    progress("report: calibration")
    section, data["calibration"] = _calibration_section(calibration, calibration_result, calibration_svg)
    sections.append(section)
    progress("report: energy landscape")
    section, data["landscape"] = _landscape_section(design, used, ab, pred)
    sections.append(section)
    if pred is not None:
        section, egap = _threshold_section(design, pred, calibration, drops, progress, window, ab)
        sections.append(section)
        if egap is not None:
            data["egap"] = egap
        if window is not None:
            sections.append(_window_section(window))
            data["window"] = window
        if design.pet.creases and design.pet.cut_length_mm > 0:
            progress("report: tuning")
            section, data["tuning"] = _tuning_section(design, calibration)
            sections.append(section)
    if drops_fit is not None:
        from leaffab.report.drops_section import drops_fit_section

        progress("report: drops fit")
        sections.append(drops_fit_section(drops_fit))
        data["drops_fit"] = drops_fit.label_json()
        headline += f" Drop-model inputs {H.esc(drops_fit.summary())}."
    if fab is not None:
        sections.append(H.Section("assembly", "Assembly", H.markdown_lite(assembly_markdown(fab, plan=shop))))
    section, data["inputs"] = _provenance_section(design, calibration, calibration_result, drops_path, data["versions"],
                                                  None if drops_fit is None else drops_fit.path)
    sections.append(section)

    p = design.pattern
    page = H.Page(title=f"leaffab report: {design.name}",
                  subtitle=f"Leaf-out origami gripper, n = {p.n_cell}, L1 = {p.L1_mm:g} mm, L2 = {p.L2_mm:g} mm; "
                           f"made by leaffab {__version__}",
                  headline=headline, sections=tuple(sections))
    return ReportResult(H.render(page), data)
