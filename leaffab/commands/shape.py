"""``leaffab shape``: the 3-D folded shape of one uniform state as OBJ, FOLD or PNG."""

from __future__ import annotations

import math

from leaffab.commands import common
from leaffab.errors import LeaffabError

HELP = "write the folded 3-D shape of a uniform state (OBJ mesh, FOLD or PNG picture)"


def register(sub) -> None:
    p = sub.add_parser(
        "shape",
        help=HELP,
        description=HELP + ". open/closed are the energy minima of the design's springs on the uniform "
        "path; flat is psi = 0. Coordinates in mm.",
    )
    common.add_design_argument(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--psi", type=float, metavar="DEG", help="Euler angle psi (< 0 open phase, > 0 closed)")
    g.add_argument("--state", choices=("open", "flat", "closed"), help="a stable state, or flat")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="FILE.obj, FILE.fold or FILE.png")
    p.set_defaults(run=run)


def run(args) -> int:
    import numpy as np

    from leaffab import atomic
    from leaffab.asbuilt import landscape
    from leaffab.kinematics import uniform
    from leaffab.kinematics.folded import display_frame, edge_fold_angles, folded_vertices
    from leaffab.pattern import pattern_for

    out = common.require_suffix(args.output, (".obj", ".fold", ".png"), "-o")
    design = common.load(args)
    pattern = pattern_for(design)
    n, alpha = pattern.n_cell, pattern.alpha_rad
    lo, hi = uniform.branch_limits(alpha)
    if args.psi is not None:
        if not (math.isfinite(args.psi) and math.degrees(lo) <= args.psi <= math.degrees(hi)):
            raise LeaffabError(f"--psi {args.psi:g}: outside the uniform path, {math.degrees(lo):g} to "
                               f"{math.degrees(hi):g} deg for n = {n}")
        psi, label = math.radians(args.psi), f"psi = {args.psi:g} deg"
    elif args.state == "flat":
        psi, label = 0.0, "flat"
    else:
        ls = landscape(design)
        state = ls.open_min if args.state == "open" else ls.closed_min
        if state is None:
            raise LeaffabError(f"{common.design_path(args)}: the design has no {args.state} stable state "
                               f"(its stable states: {', '.join(m.phase for m in ls.minima) or 'none'})")
        psi = state.psi_rad
        label = f"{args.state} state"
    rm = np.full(n, float(uniform.rho_main(psi, alpha)))
    rb = np.full(n, float(uniform.rho_boundary(psi)))
    coords = display_frame(folded_vertices(pattern, rm, rb), pattern)
    title = f"{design.name}: {label} (psi {math.degrees(psi):.2f} deg)"
    suffix = out.suffix.lower()
    if suffix == ".obj":
        from leaffab.exports.obj import obj_text

        data = obj_text(pattern, coords, title=title).encode()
    elif suffix == ".fold":
        from leaffab.exports.fold_frames import folded_fold_json

        data = folded_fold_json(pattern, [(coords, edge_fold_angles(pattern, rm, rb), title)], title=title).encode()
    else:
        from leaffab.exports.render import state_png

        data = state_png(pattern, coords, title=title)
    atomic.write_bytes(out, data, protect=common.inputs(args, design))
    print(f"{label}: psi = {math.degrees(psi):.4f} deg, rho_M = {math.degrees(rm[0]):.4f} deg, "
          f"rho_B = {math.degrees(rb[0]):.4f} deg")
    return 0
