"""``manifest.json``: what was cut, per layer and per PET crease (Contract), plus the
numbers behind the comb gaps so a reviewer can redo them."""

from __future__ import annotations

import json
import math

import numpy as np


def rounded(x: float) -> float:
    """``x`` to 0.1 um (mm) or 1e-4 deg, as every number of a manifest is written (-0.0 as 0.0)."""
    return round(float(x), 4) + 0.0


def bbox_mm(pieces):
    """Bounding box of the pieces together (the union's bounds, without building the union)."""
    if not pieces:
        return None
    b = np.array([p.bounds for p in pieces])
    return [rounded(b[:, 0].min()), rounded(b[:, 1].min()), rounded(b[:, 2].max()), rounded(b[:, 3].max())]


def manifest_dict(fab, *, formats=("dxf", "svg")) -> dict:
    d = fab.design
    layers = []
    for lc in fab.compensated:
        s = lc.layer
        entry = {
            "name": s.name,
            "material": s.spec.material,
            "thickness_mm": s.spec.thickness_mm,
            "role": s.role,
            "files": [f"{s.name}.{f}" for f in formats],
            "pieces": len(lc.pieces),
            "bbox_mm": bbox_mm(lc.pieces),
            "z_mm": [rounded(s.z_bottom_mm), rounded(s.z_top_mm)],
        }
        if lc.lines:
            entry["cut_lines"] = len(lc.lines)
        if lc.liner:
            entry["liner_pieces"] = len(lc.liner)
        if lc.waste:
            entry["waste_pieces"] = len(lc.waste)
            entry["tabs"] = sum(len(t) for t in lc.tabs)
        layers.append(entry)
    creases = []
    for f in fab.frames:
        lay = fab.layouts[f.crease]
        creases.append({
            "crease": f.label,
            "assignment": f.assignment,
            "valley_max_deg": rounded(math.degrees(fab.ranges.valley_max_rad[f.crease])),
            "mountain_max_deg": rounded(math.degrees(fab.ranges.mountain_max_rad[f.crease])),
            "band_half_width_mm": rounded(fab.half_widths[f.crease]),
            "teeth": lay.n_columns,
            "toothed_layers": sorted(k for k, t in fab.plan.toothed[f.crease].items() if t),
            "gaps_mm": {k: rounded(g.gap_mm) for k, g in fab.gaps[f.crease].items()},
        })
    snips = next((lc.tabs for lc in fab.compensated if lc.layer.role == "stiffener"), ())
    pet = [{
        "crease": st.frame.label,
        "covered_length_mm": rounded(st.perforation.covered_length_mm),
        "cuts": st.perforation.n_cuts,
        "w_eff_mm": rounded(st.perforation.w_eff_mm),
        "covered_mm": [rounded(v) for v in st.perforation.covered],
        "cut_positions_mm": [[rounded(a), rounded(b)] for a, b in st.perforation.cuts],
        "tab_snip_lines_mm": [[[rounded(x), rounded(y)] for x, y in ln.coords] for ln in tabs],
    } for st, tabs in zip(fab.strips, snips or [()] * len(fab.strips))]
    x0, y0, x1, y1 = fab.marks.frame_mm
    return {
        "design": d.name,
        "units": "mm",
        "kerf_mm": fab.kerf_mm,
        "kerf_compensated": True,
        "sheet_mm": list(d.fabrication.sheet_mm),
        "frame_mm": [rounded(x0), rounded(y0), rounded(x1), rounded(y1)],
        "registration_holes_mm": [[rounded(x), rounded(y)] for x, y in fab.marks.holes],
        "stable_psi_deg": [rounded(math.degrees(fab.ranges.psi_open_rad)), rounded(math.degrees(fab.ranges.psi_closed_rad))],
        "fold_margin_deg": d.fabrication.fold_margin_deg,
        "layers": layers,
        "pet_creases": pet,
        "creases": creases,
    }


def manifest_json(fab, *, formats=("dxf", "svg")) -> str:
    return json.dumps(manifest_dict(fab, formats=formats), indent=2, allow_nan=False) + "\n"
