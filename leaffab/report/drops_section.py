"""The report's section on a drops fit (docs/model.md §10): the drops, the fitted probabilities of
each outcome over height, and the fitted values against their defaults."""

from __future__ import annotations

from leaffab.report import html as H


def _mm(h_m) -> str:
    return "none up to the search limit" if h_m is None else f"{h_m * 1000:.1f} mm"


def _band(b) -> str:
    if b is None:
        return "—"
    lo, hi = b
    return f"{_mm(lo)} to {'beyond the search limit' if hi is None else _mm(hi)}"


def drops_fit_section(fit) -> H.Section:
    """The section for a :class:`~leaffab.dropfit.use.DropsFit`."""
    from leaffab.dropfit.plot import probability_figure

    doc = fit.doc
    synthetic = doc["drops"].get("synthetic")
    rows = []
    for name, p in doc["params"].items():
        lo, hi = p["interval"]
        rows.append([name, f"{p['value']:.4g}", f"{lo:.4g} to {hi:.4g}", f"{p['default']:.4g}",
                     f"{p['range'][0]:g} to {p['range'][1]:g}", "yes" if doc["identifiable"][name] else "no (flat profile)"])
    body = (f"<p><strong>{H.esc(doc['label'])}</strong>: {doc['n_drops']} drops from "
            f"<code>{H.esc(doc['drops']['file'])}</code>"
            + (" (the file says they are <strong>SYNTHETIC</strong>)" if synthetic else "")
            + f", fitted in <code>{H.esc(fit.path.name)}</code>. Every result of this report that depends on these "
            "inputs uses the fitted values.</p>")
    body += H.table(["input (design key)", "fitted", "95 % interval", "default", "plausible range", "identifiable"], rows)
    s_lo, s_hi = doc["scatter_interval_mm"]
    w = doc["window"]
    body += H.table(["quantity", "value"], [
        ["scatter s of the effective drop height", f"{doc['scatter_mm']:.1f} mm (95 % {s_lo:.1f} to {s_hi:.1f} mm)"],
        ["log-likelihood", f"{doc['log_likelihood']:.3f}"],
        [f"h_trigger at the fit ({w['ball_mass_g']:g} g ball)", f"{_mm(w['h_trigger_m'])} (band {_band(w['h_trigger_band_m'])})"],
        ["h_escape at the fit", f"{_mm(w['h_escape_m'])} (band {_band(w['h_escape_band_m'])})"],
    ])
    covers = f" They cover {H.esc(doc['interval_covers'])}." if doc.get("interval_covers") else ""
    body += (f"<p>{H.esc(doc['method'])}. Intervals: {H.esc(doc['interval_method'])}.{covers} The window's band "
             f"covers {H.esc(w['band_covers'])}.</p>")
    body += H.figure(probability_figure(doc, title="Outcome probabilities at the fitted values"
                                        + (" (SYNTHETIC drops)" if synthetic else "")),
                     "Probability of each outcome over the drop height at the fitted inputs and scatter; the fitted "
                     "drops above the curves (cross: no trigger, circle: grasp, triangle: triggered but not held); "
                     "dashed lines the window's ends, grey their bands.")
    if doc["warnings"]:
        body += "<ul>" + "".join(f"<li>{H.esc(t)}</li>" for t in doc["warnings"]) + "</ul>"
    rows = [[r["line"], f"{r['height_mm']:g} mm", r["outcome"],
             "design's" if r["ball_mass_g"] is None and r["ball_radius_mm"] is None else
             f"{r['ball_mass_g'] or '-'} g, {r['ball_radius_mm'] or '-'} mm"] for r in doc["drops"]["rows"]]
    body += (f"<details><summary>The {doc['n_drops']} drops fitted</summary>"
             + H.table(["line", "height", "outcome", "ball"], rows) + "</details>")
    return H.Section("drops-fit", "Learning from drops", body)
