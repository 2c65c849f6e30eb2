"""``leaffab xi-map``: dE_g, dE_r and xi over the plane of rest angles (paper Fig 2c)."""

from __future__ import annotations

from leaffab.commands import common

XI_TIE = 1e-9
"""|xi| below this is a tie (dE_g = dE_r to rounding) in the summary."""

HELP = "energy gaps and xi over rest_main in [0, 180] deg x rest_boundary in [-180, 0] deg"


def register(sub) -> None:
    p = sub.add_parser(
        "xi-map",
        help=HELP,
        description=HELP + " (paper Fig 2c). Prints a summary; --csv writes the grid (energies in J).",
    )
    common.add_design_argument(p)
    p.add_argument("--step", type=float, default=1.0, metavar="DEG",
                   help="grid step of both rest angles, deg in [0.1, 180] (default 1: 181 x 181 points)")
    p.add_argument("--csv", metavar="FILE", help="write rest_main_deg,rest_boundary_deg,delta_E_g_J,"
                   "delta_E_r_J,xi, one row per grid point (J; empty where not bistable)")
    p.add_argument("--plot", metavar="FILE", help="write the xi surface with its xi = 0 contour (rest "
                   "angles in deg) as .svg or .png")
    p.add_argument("--plot-family", metavar="FILE", help="write E(psi) (mJ over deg) for rest_main = "
                   "-rest_boundary = 0, 20, ..., 180 deg (paper Fig 2a) as .svg or .png")
    p.set_defaults(run=run)


def run(args) -> int:
    import numpy as np

    from leaffab import atomic
    from leaffab.asbuilt import landscape, solve, xi_map
    from leaffab.energy.landscape import xi_csv

    for path, option in ((args.plot, "--plot"), (args.plot_family, "--plot-family")):
        if path:
            from leaffab.plots.landscape import check_plot_path

            check_plot_path(path, option)
    if args.csv:
        common.require_suffix(args.csv, (".csv",), "--csv")
    design = common.load(args)
    from leaffab.energy.landscape import check_xi_step

    check_xi_step(args.step)
    ab = solve(design)
    m = xi_map(design, step_deg=args.step, as_built=ab)
    protect = common.inputs(args, design)
    outputs = []
    if args.csv:
        outputs.append((args.csv, xi_csv(m).encode()))
    if args.plot or args.plot_family:
        from leaffab.plots import landscape as pl

        if args.plot:
            fig = pl.xi_figure(m, title=f"{design.name}: energy ratio $\\xi$")
            outputs.append((args.plot, pl.render(fig, args.plot)))
        if args.plot_family:
            curves = [(r, landscape(design, rest_main_deg=r, rest_boundary_deg=-r, as_built=ab))
                      for r in range(0, 181, 20)]
            outputs.append((args.plot_family, pl.render(pl.family_figure(curves), args.plot_family, "--plot-family")))
    atomic.write_many(outputs, protect=protect)
    bi = m.bistable
    n = m.xi.size
    print(f"{design.name}: {len(m.rest_main_deg)} x {len(m.rest_boundary_deg)} rest-angle pairs "
          f"(step {args.step:g} deg), bistable at {int(bi.sum())} of {n}")
    if bi.any():
        # xi of a symmetric landscape is 0 up to rounding (1e-16); counting its sign would split
        # the equal-gap pairs at random between the two classes.
        xi = np.where(np.abs(m.xi[bi]) < XI_TIE, 0.0, m.xi[bi])
        print(f"  xi from {xi.min():.4f} to {xi.max():.4f}; dE_g > dE_r (xi > 0) at {int((xi > 0).sum())}, "
              f"dE_g < dE_r at {int((xi < 0).sum())}, equal at {int((xi == 0).sum())}")
        g = m.delta_E_g_J[bi] * 1000
        r = m.delta_E_r_J[bi] * 1000
        print(f"  dE_g from {g.min():.4f} to {g.max():.4f} mJ; dE_r from {r.min():.4f} to {r.max():.4f} mJ")
    for note in ab.notes:
        print(f"  note: {note}")
    return 0
