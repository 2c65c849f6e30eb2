"""``leaffab landscape``: stable states, peak and energy gaps along the uniform path."""

from __future__ import annotations

import math

from leaffab.commands import common

HELP = ("energy landscape along the uniform grasping path: stable states, peak, dE_g, dE_r, xi, and the "
        "lowest barrier over all rigid motions")


def _angle(text: str) -> float:
    import argparse

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an angle in deg, got {text!r}") from None
    if not (math.isfinite(v) and -180.0 <= v <= 180.0):
        raise argparse.ArgumentTypeError(f"must be a rest angle in [-180, 180] deg, got {text}")
    return v


def register(sub) -> None:
    p = sub.add_parser(
        "landscape",
        help=HELP,
        description=HELP + " (docs/model.md §4, §4a and §5). Prints a summary in mJ, or JSON with --json "
        "(energies in J, angles in deg).",
    )
    common.add_design_argument(p)
    p.add_argument("--rest-main", type=_angle, metavar="DEG",
                   help="rest angle of the inner main crease, deg in [-180, 180] (default: the design's)")
    p.add_argument("--rest-boundary", type=_angle, metavar="DEG",
                   help="rest angle of the boundary crease, deg in [-180, 180] (default: the design's)")
    p.add_argument("--points", type=int, default=None, metavar="N",
                   help="samples of the path (count, >= 11; default 2001); extrema are then refined "
                   "to 1e-6 of the sample spacing")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (energies in J, angles in deg) instead of the summary")
    p.add_argument("--all-starts", action="store_true",
                   help="relax every start of the min-path search (seeded perturbations and the sequential "
                   "one too), even where the uniform path already has the least peak a path can have")
    p.add_argument("--plot", metavar="FILE", help="write E(psi) with minima, peak and gaps (E in mJ, "
                   "psi in deg) as .svg or .png")
    p.add_argument("--plot-path", metavar="FILE", help="write the folding path in (rho_M, rho_B, psi) "
                   "space (deg) as .svg or .png")
    p.set_defaults(run=run)


def _min_path_lines(mp, mJ) -> list[str]:
    if mp is None:
        return []
    same = "lower than the uniform path's" if mp.lower_than_uniform else "the uniform path's"
    lines = [f"  lowest path over all rigid motions: dE_g = {mJ(mp.barrier_J)}, peak at psi = "
             f"{mp.peak_psi_deg:.4f} deg ({same}: {mJ(mp.uniform_barrier_J)})",
             f"    every path passes the flat state, so none is below E_flat - E_open = {mJ(mp.flat_bound_J)}; "
             + ("search converged" if mp.converged and mp.valid else f"search: {mp.reason}")]
    for name, ok in (("open", mp.open_stable), ("closed", mp.closed_stable)):
        if ok is False:
            lines.append(f"    the uniform {name} minimum is not a minimum over all rigid states: "
                         "the leaf would leave it for a non-uniform state")
    return lines


def _summary(design, ls, mp=None) -> str:
    def mJ(v: float) -> str:
        return f"{v * 1000:.4f} mJ"

    lines = [
        f"{design.name}: n = {design.pattern.n_cell}, rest angles main {ls.rest_main_deg:g} deg, "
        f"boundary {ls.rest_boundary_deg:g} deg",
        ("bistable" if ls.bistable else "monostable") + f": {ls.stable_states} stable state"
        + ("s" if ls.stable_states != 1 else ""),
    ]
    for name, m in (("open minimum", ls.open_min), ("flat minimum", ls.flat_min), ("closed minimum", ls.closed_min)):
        if m is not None:
            end = "  (branch end: panels meet)" if m.at_branch_end else ""
            lines.append(f"  {name:<15} psi = {m.psi_deg:9.4f} deg   E = {mJ(m.energy_J)}{end}")
    if ls.peak is not None:
        lines.append(f"  {'peak':<15} psi = {ls.peak.psi_deg:9.4f} deg   E = {mJ(ls.peak.energy_J)}")
        lines.append(f"  dE_g = {mJ(ls.delta_E_g_J)} (to trigger the grasp)")
        lines.append(f"  dE_r = {mJ(ls.delta_E_r_J)} (to release it)")
        lines.append(f"  xi   = {ls.xi:.4f}")
        lines += _min_path_lines(mp, mJ)
    else:
        lines.append("  no energy barrier: dE_g, dE_r and xi are undefined")
    return "\n".join(lines)


def run(args) -> int:
    from leaffab.asbuilt import landscape, solve
    from leaffab.energy.landscape import DEFAULT_POINTS
    from leaffab.errors import LeaffabError

    plots = [(args.plot, "--plot"), (args.plot_path, "--plot-path")]
    for path, option in plots:
        if path:
            from leaffab.plots.landscape import check_plot_path

            check_plot_path(path, option)
    points = DEFAULT_POINTS if args.points is None else args.points
    if points < 11:
        raise LeaffabError(f"--points: need at least 11 samples of the path, got {points}")
    design = common.load(args)
    ab = solve(design)
    ls = landscape(design, rest_main_deg=args.rest_main, rest_boundary_deg=args.rest_boundary, points=points,
                   as_built=ab)
    from leaffab.paths.search import min_energy_path

    mp = min_energy_path(design, ls, springs=ab.springs_of(rest_main_deg=args.rest_main,
                                                           rest_boundary_deg=args.rest_boundary),
                         all_starts=args.all_starts)
    if args.plot or args.plot_path:
        from leaffab import atomic
        from leaffab.plots import landscape as pl

        title = f"{design.name}: rest ({ls.rest_main_deg:g}, {ls.rest_boundary_deg:g}) deg"
        outputs = []
        if args.plot:
            outputs.append((args.plot, pl.render(pl.landscape_figure(ls, title=title), args.plot)))
        if args.plot_path:
            fig = pl.path_figure(ls.path, title=f"{design.name}: uniform folding path (n = {design.pattern.n_cell})")
            outputs.append((args.plot_path, pl.render(fig, args.plot_path, "--plot-path")))
        atomic.write_many(outputs, protect=common.inputs(args, design))
    if args.json:
        extra = mp.as_json() if mp is not None else {"min_path_barrier_J": None, "min_path_psi_deg": None,
                                                     "min_path": None}
        common.print_json({**ls.as_json(), **extra, "as_built": ab.as_json()})
    else:
        print(_summary(design, ls, mp))
        for note in ab.notes:
            print(f"  note: {note}")
    return 0
