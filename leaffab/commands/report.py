"""``leaffab report``: one self-contained HTML report and its JSON sidecar."""

from __future__ import annotations

from leaffab.commands import common

HELP = "write the HTML report (figures inline, no network) and a JSON sidecar with the same numbers"


def register(sub) -> None:
    p = sub.add_parser("report", help=HELP, description=HELP + ". The sidecar is REPORT.json beside REPORT.html.")
    common.add_design_argument(p)
    common.add_calibration_arguments(p)
    p.add_argument("--drops", metavar="FILE.csv", help="drop-test results, columns height_mm (mm), outcome "
                   "(no_trigger, grasp or trigger_no_hold)")
    common.add_drops_fit_argument(p)
    p.add_argument("--band", action="store_true", help="add the bands of the capture window (leaffab window "
                   "--band; about 10 s) and, for the paper's prototype, the input values its 360 mm drop would need")
    common.add_design_space_grid_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="REPORT.html", help="report file to write")
    p.set_defaults(run=run)


def run(args) -> int:
    import json

    from leaffab import atomic
    from leaffab.prediction.drops import read_drops
    from leaffab.report.document import make_report

    out = common.require_suffix(args.output, (".html", ".htm"), "-o")
    grid = common.design_space_grid(args)
    loaded = common.load(args)
    design, fit = common.drops_fit(args, loaded)
    sidecar = out.with_suffix(".json")
    # before any work: a report over an input (or a folder in the way) is refused at once
    atomic.check_targets([sidecar, out], protect=common.inputs(args, loaded))
    drops = read_drops(args.drops) if args.drops else ()
    values, result = common.calibration_inputs(args, design)
    from leaffab.asbuilt import solve
    from leaffab.dropfit.use import fitted_drop_inputs
    from leaffab.dynamics.answer import inputs_from_args, report_window
    from leaffab.prediction.threshold import NotBistableError

    ab = solve(design)  # one laminate as cut for the window and the report
    try:
        inputs = inputs_from_args(args, design, as_built=ab, resolved=(values, result))  # fitted once, above
        window = report_window(design, fitted_drop_inputs(inputs, fit), band=args.band, progress=common.progress)
    except NotBistableError:
        window = None
    rep = make_report(design, calibration=values, calibration_result=result, drops=drops, drops_path=args.drops,
                      progress=common.progress, window=window, space_grid=grid, as_built=ab, drops_fit=fit)
    atomic.write_many({sidecar: (json.dumps(rep.data, indent=1, allow_nan=False) + "\n").encode(),
                       out: rep.html.encode()}, protect=common.inputs(args, loaded))
    print(out)
    return 0
