"""``leaffab simulate``: a rigid-origami folding path with some cells' main creases driven
(paper Fig 5)."""

from __future__ import annotations

import math

from leaffab.commands import common
from leaffab.errors import LeaffabError

HELP = "simulate a non-uniform grasp: drive some cells' main creases, solve the rest (rigid origami)"
_MAX_STEP_DEG = 10.0


def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help=HELP,
        description=HELP + ". Starts on the uniform closed branch at rho_M = 7.1 deg (or --start-psi); "
        "the controlled main creases advance by --step-deg per step, the others take the minimum-norm "
        "increment that keeps the loop at O closed, mountain/valley bounds held. Angles in degrees.",
    )
    common.add_design_argument(p)
    p.add_argument("--control", required=True, metavar="CELLS",
                   help="cells whose main creases are driven, e.g. 1,2 (pinch) or 1,2,3 (alligator clip); "
                   "cells are numbered 1..n counter-clockwise; all cells (or 'all') is the uniform mode")
    p.add_argument("--step-deg", type=float, default=0.5, metavar="DEG",
                   help=f"control increment per step, 0 < DEG <= {_MAX_STEP_DEG:g} (default 0.5)")
    p.add_argument("--max-steps", type=int, metavar="N", help="at most N steps after the start (count; default: until the path ends)")
    p.add_argument("--start-psi", type=float, metavar="DEG",
                   help="start on the uniform path at this Euler angle instead (psi < 0 open, > 0 closed)")
    p.add_argument("--json", action="store_true", help="print the path as JSON")
    p.add_argument("--plot", metavar="FILE",
                   help="energy and configuration-space plot (.png, .svg or .pdf), with the uniform path "
                   "and any --compare paths")
    p.add_argument("--compare", action="append", default=[], metavar="CELLS",
                   help="another control set drawn on --plot (repeatable)")
    p.add_argument("--config-plane", metavar="A-B,C-D",
                   help="configuration-space axes rho_MA - rho_MB and rho_MC - rho_MD (default 2-4,3-5, "
                   "cell numbers taken modulo n)")
    p.add_argument("--fold", metavar="FILE", help="FOLD file with one 3-D frame per step")
    p.add_argument("--gif", metavar="FILE", help="animated GIF of the folding path")
    p.set_defaults(run=run)


def parse_cells(text: str, n_cell: int, option: str = "--control") -> tuple[int, ...]:
    """Cell numbers from ``"1,2,3"`` (or ``"all"``): integers 1..n, no repeats."""
    if text.strip().lower() == "all":
        return tuple(range(1, n_cell + 1))
    parts = [s.strip() for s in text.split(",")]
    cells = []
    for s in parts:
        try:
            c = int(s)
        except ValueError:
            raise LeaffabError(f"{option} {text!r}: {s!r} is not a cell number (expected e.g. 1,2)") from None
        if not 1 <= c <= n_cell:
            raise LeaffabError(f"{option} {text!r}: cell {c} does not exist; cells are 1..{n_cell}")
        if c in cells:
            raise LeaffabError(f"{option} {text!r}: cell {c} is listed twice")
        cells.append(c)
    return tuple(sorted(cells))


def parse_plane(text: str | None, n_cell: int) -> tuple[tuple[int, int], tuple[int, int]]:
    """Axes of the configuration-space plot; the default is the paper's (2-4, 3-5)."""
    if text is None:
        return ((2 - 1) % n_cell + 1, (4 - 1) % n_cell + 1), ((3 - 1) % n_cell + 1, (5 - 1) % n_cell + 1)
    try:
        pairs = [tuple(int(c) for c in part.split("-")) for part in text.split(",")]
    except ValueError:
        pairs = []
    if len(pairs) != 2 or any(len(p) != 2 for p in pairs):
        raise LeaffabError(f"--config-plane {text!r}: expected two differences such as 2-4,3-5")
    for a in (c for p in pairs for c in p):
        if not 1 <= a <= n_cell:
            raise LeaffabError(f"--config-plane {text!r}: cell {a} does not exist; cells are 1..{n_cell}")
    return pairs[0], pairs[1]


def check_start_psi(psi_deg: float | None, n_cell: int) -> float | None:
    if psi_deg is None:
        return None
    from leaffab.kinematics.uniform import branch_limits

    lo, hi = (math.degrees(v) for v in branch_limits(math.pi / n_cell))
    if not (math.isfinite(psi_deg) and lo <= psi_deg <= hi):
        raise LeaffabError(f"--start-psi {psi_deg:g}: outside the uniform path, {lo:g} to {hi:g} deg for n = {n_cell}")
    if abs(psi_deg) < 1e-3:
        raise LeaffabError(f"--start-psi {psi_deg:g}: the flat state is singular (the crease axes are coplanar); "
                           "start slightly folded")
    return math.radians(psi_deg)


def _suffix(path, suffixes, option):
    return common.require_suffix(path, suffixes, option) if path else None


def path_frames(pattern, path, *, max_frames: int | None = None):
    """(coords, edge fold angles, title) of the steps of ``path`` in the display frame, evenly
    subsampled to at most ``max_frames`` (always keeping the first and last)."""
    import numpy as np

    from leaffab.kinematics.folded import display_frame, edge_fold_angles, folded_vertices

    idx = np.arange(len(path.control_rad))
    if max_frames is not None and idx.size > max_frames:
        idx = np.unique(np.round(np.linspace(0, idx.size - 1, max_frames)).astype(int))
    cells = ",".join(map(str, path.controlled_cells))
    out = []
    for i in idx:
        rm, rb = path.rho_main_rad[i], path.rho_boundary_rad[i]
        coords = display_frame(folded_vertices(pattern, rm, rb), pattern)
        title = f"cells {cells} driven, Δρ_C = {math.degrees(path.control_rad[i]):.1f} deg"
        out.append((coords, edge_fold_angles(pattern, rm, rb), title))
    return out


def run(args) -> int:
    import numpy as np

    from leaffab import atomic
    from leaffab.asbuilt import solve
    from leaffab.energy.springs import path_energy_J
    from leaffab.kinematics import rigid
    from leaffab.pattern import pattern_for

    design = common.load(args)
    n = design.pattern.n_cell
    cells = parse_cells(args.control, n)
    compare = [parse_cells(c, n, "--compare") for c in args.compare]
    plane = parse_plane(args.config_plane, n)
    if not (math.isfinite(args.step_deg) and 0 < args.step_deg <= _MAX_STEP_DEG):
        raise LeaffabError(f"--step-deg {args.step_deg:g}: must be > 0 and <= {_MAX_STEP_DEG:g}")
    if args.max_steps is not None and args.max_steps < 0:
        raise LeaffabError(f"--max-steps {args.max_steps}: must be >= 0")
    from leaffab.limits import check_fold_frames, check_simulate

    paths = 1 + (len(compare) + (len(cells) < n and tuple(range(1, n + 1)) not in compare) if args.plot else 0)
    check_simulate(args.step_deg, args.max_steps, n, paths)
    if args.fold:
        check_fold_frames(args.step_deg, args.max_steps)
    psi = check_start_psi(args.start_psi, n)
    plot_fmt = _suffix(args.plot, (".png", ".svg", ".pdf"), "--plot")
    _suffix(args.fold, (".fold",), "--fold")
    _suffix(args.gif, (".gif",), "--gif")

    pattern = pattern_for(design)
    springs = solve(design, pattern=pattern).springs
    step = math.radians(args.step_deg)

    def solve(cs, max_steps=args.max_steps):
        p = rigid.simulate(n, cs, step_rad=step, max_steps=max_steps, start_psi_rad=psi)
        return p, path_energy_J(p, springs)

    path, energy = solve(cells)
    outputs = {}
    if args.plot:
        from leaffab.exports.render import paths_figure

        shown = [(f"cells {','.join(map(str, cells))}", path, energy)]
        for cs in compare:
            shown.append((f"cells {','.join(map(str, cs))}", *solve(cs)))
        if len(cells) < n and tuple(range(1, n + 1)) not in compare:
            shown.append(("uniform", *solve(tuple(range(1, n + 1)))))
        outputs[args.plot] = paths_figure(shown, plane=plane, fmt=plot_fmt.suffix.lower()[1:])
    if args.fold:
        from leaffab.exports.fold_frames import folded_fold_json

        title = f"{design.name}: cells {','.join(map(str, cells))} driven"
        outputs[args.fold] = folded_fold_json(pattern, path_frames(pattern, path), title=title).encode()
    if args.gif:
        from leaffab.exports.render import path_gif

        frames = path_frames(pattern, path, max_frames=60)
        outputs[args.gif] = path_gif(pattern, [f[0] for f in frames], [f[2] for f in frames])
    atomic.write_many(outputs, protect=common.inputs(args, design))

    steps = [
        {
            "control_deg": math.degrees(float(path.control_rad[i])),
            "rho_main_deg": np.degrees(path.rho_main_rad[i]).tolist(),
            "rho_boundary_deg": np.degrees(path.rho_boundary_rad[i]).tolist(),
            "energy_J": float(energy[i]),
            "closure_residual": float(path.closure_residual[i]),
        }
        for i in range(len(path.control_rad))
    ]
    if args.json:
        common.print_json({"controlled_cells": list(cells), "steps": steps, "stop_reason": path.stop_reason})
        return 0
    i_min = int(np.argmin(energy))
    last = steps[-1]
    print(f"controlled cells: {','.join(map(str, cells))} of {n}; {len(steps) - 1} steps of {args.step_deg:g} deg")
    print(f"stopped: {path.stop_reason}")
    print(f"final control: {last['control_deg']:.2f} deg")
    print("final rho_M (deg): " + " ".join(f"{v:.2f}" for v in last["rho_main_deg"]))
    print("final rho_B (deg): " + " ".join(f"{v:.2f}" for v in last["rho_boundary_deg"]))
    print(f"lowest energy: {energy[i_min] * 1000:.4g} mJ at control {steps[i_min]['control_deg']:.2f} deg")
    print(f"max closure residual: {path.closure_residual.max():.2e}")
    return 0
