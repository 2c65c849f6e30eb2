"""``manifest.json``: what was cut, per layer and per PET crease (Contract), plus the
numbers behind the comb gaps so a reviewer can redo them, and the shop plan (docs/model.md §8):
the placement on the bed, how each layer is cut (laser layers, depths, face up, mirrored, the
starting laser settings, a small layer's patch), the weeding list with its steps, the pins and the
PET bond check. Coordinates are those of the cut files (turned with the part when ``rotated_deg``
is 90; a mirrored layer's file is the mirror image of its entry here)."""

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


def _box(g):
    return [rounded(v) for v in g.bounds] if g is not None else None


def manifest_dict(fab, *, formats=("dxf", "svg"), plan=None) -> dict:
    from leaffab.fabrication.jig import pin_check
    from leaffab.fabrication.layout import carrier_material, laser_params
    from leaffab.fabrication.peel import bond_checks
    from leaffab.fabrication.shop import shop_plan

    plan = plan if plan is not None else shop_plan(fab)
    pl = plan.placement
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
            "bbox_mm": bbox_mm([pl.geom(p) for p in lc.pieces]),
            "z_mm": [rounded(s.z_bottom_mm), rounded(s.z_top_mm)],
        }
        sheet = plan.sheet(s.name)
        proc = sheet.process
        carried = {"REGISTRATION", "ENGRAVE", "WINDOW", "FRAME"} if proc.carrier else set()
        entry.update({
            "sheet": proc.sheet,
            "face_up": proc.face_up,
            "liner": proc.liner,
            "mirrored": proc.mirrored,
            "laser_layers": {"loose": list(proc.loose), "stack": list(proc.stack)},
            "cut_kinds": {k: proc.kinds[k] for k in proc.laser_layers},
            "laser": {k: vars(laser_params(d, carrier_material(plan) if k in carried else s.spec.material,
                                           proc.kinds[k])) for k in proc.laser_layers},
        })
        if sheet.patch is not None:
            entry["patch_mm"] = _box(sheet.patch)
            entry["carrier_window_mm"] = _box(sheet.window)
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
    snips = next((tuple(tuple(pl.geom(t) for t in ts) for ts in lc.tabs)
                  for lc in fab.compensated if lc.layer.role == "stiffener"), ())
    pet = [{
        "crease": st.frame.label,
        "covered_length_mm": rounded(st.perforation.covered_length_mm),
        "cuts": st.perforation.n_cuts,
        "w_eff_mm": rounded(st.perforation.w_eff_mm),
        "covered_mm": [rounded(v) for v in st.perforation.covered],
        "cut_positions_mm": [[rounded(a), rounded(b)] for a, b in st.perforation.cuts],
        "tab_snip_lines_mm": [[[rounded(x), rounded(y)] for x, y in ln.coords] for ln in tabs],
    } for st, tabs in zip(fab.strips, snips or [()] * len(fab.strips))]
    x0, y0, x1, y1 = plan.marks.frame_mm
    steps, items = plan.traveler
    pins = pin_check(plan)
    return {
        "design": d.name,
        "units": "mm",
        "kerf_mm": fab.kerf_mm,
        "kerf_compensated": True,
        "sheet_mm": list(d.fabrication.sheet_mm),
        "rotated_deg": pl.rotated_deg,
        "mirror_axis_x_mm": float(plan.mirror_x_mm),
        "frame_mm": [rounded(x0), rounded(y0), rounded(x1), rounded(y1)],
        "registration_holes_mm": [[rounded(x), rounded(y)] for x, y in plan.marks.holes],
        "test_squares_mm": [_box(sq) for sq in plan.tests.squares],
        "pins": {"pin_height_mm": pins.pin_height_mm, "top_of_sheets_mm": rounded(pins.top_mm),
                 "lowest_cut_mm": rounded(pins.lowest_cut_mm), "lowest_cut": pins.lowest_cut,
                 "head_clearance_mm": pins.head_clearance_mm, "head_gap_mm": rounded(pins.head_gap_mm)},
        "weeding": [{"layer": w.layer, "waste": w.what, "pieces": w.pieces, "area_mm2": rounded(w.area_mm2),
                     "step": steps.number(w.step)} for w in items],
        "pet_bonds": [{"crease": c.crease, "fold_deg": rounded(c.angle_deg), "rest_deg": rounded(c.rest_deg),
                       "moment_Nmm": rounded(c.moment_Nmm), "bond_area_mm2": rounded(c.bond_area_mm2),
                       "peel_N_per_mm": c.peel_N_per_mm, "capacity_Nmm": rounded(c.capacity_Nmm), "margin": rounded(c.margin),
                       "holds": c.holds} for c in bond_checks(fab)],
        "stable_psi_deg": [rounded(math.degrees(fab.ranges.psi_open_rad)), rounded(math.degrees(fab.ranges.psi_closed_rad))],
        "fold_margin_deg": d.fabrication.fold_margin_deg,
        "adhesive_inset_mm": d.fabrication.adhesive_inset_mm,
        "layers": layers,
        "pet_creases": pet,
        "creases": creases,
    }


def manifest_json(fab, *, formats=("dxf", "svg"), plan=None) -> str:
    return json.dumps(manifest_dict(fab, formats=formats, plan=plan), indent=2, allow_nan=False) + "\n"


def manifest_notes(manifest: dict) -> list[str]:
    """Notes for the user from a manifest's checks: pins too short for the stack, PET bonds that the
    peel check finds too small."""
    from leaffab.fabrication.jig import ENGAGE_MM

    pins = manifest.get("pins")
    out = []
    if pins and pins["pin_height_mm"] < pins["top_of_sheets_mm"] + ENGAGE_MM:
        out.append(f"[fabrication] pin_height_mm {pins['pin_height_mm']:g}: shorter than the sheets on the pins "
                   f"({pins['top_of_sheets_mm']:g} mm) plus {ENGAGE_MM:g} mm; see assembly.md, the pin jig")
    weak = [b for b in manifest.get("pet_bonds", []) if not b["holds"]]
    if not weak:
        return out
    from leaffab.fabrication.peel import weak_bond_advice

    worst = min(weak, key=lambda b: b["margin"])
    return out + [f"the PET bonds of {len(weak)} strip(s) hold only {worst['margin']:.2f} of the moment their crease puts "
            f"on them at {worst['fold_deg']:g} deg by the peel check (docs/model.md §8): "
            f"{weak_bond_advice(worst['peel_N_per_mm'])}; see assembly.md, PET bonds"]
