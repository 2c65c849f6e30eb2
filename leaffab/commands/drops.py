"""``leaffab drops fit`` and ``leaffab drops next``: learn the drop model's unknown inputs from the
user's drops, and say where to drop next (docs/model.md §10)."""

from __future__ import annotations


from leaffab.commands import common
from leaffab.commands.quantities import BALL_BARE_ABOVE_G, design_option

HELP = "fit drop-model inputs to your own drop tests, or find the next drop height"
FIT_HELP = ("fit drop-model inputs (design keys) to drop results by maximum likelihood of an ordinal probit "
            "model, with 95 %% profile-likelihood intervals and the refitted window")
NEXT_HELP = "the next drop height that most reduces the uncertainty of the window's ends (a Bayesian design)"


def _common(p) -> None:
    common.add_design_argument(p)
    p.add_argument("drops_file", metavar="DROPS.csv",
                   help="drop results: columns height_mm, outcome (no_trigger, grasp, trigger_no_hold; also none, "
                   "held, caught, escaped, 0, 1, 2) and optionally ball_mass_g, ball_radius_mm; at least 3 drops")
    p.add_argument("--param", action="extend", nargs="+", metavar="NAME",
                   help="design keys to fit (ball.restitution, dynamics.loss_factor); default: the one the drops "
                   "inform most")
    common.add_calibration_arguments(p)
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="processes that simulate windows (default: the cores, at most 2)")
    common.add_progress_arguments(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def register(sub) -> None:
    p = sub.add_parser("drops", help=HELP, description=HELP + " (docs/model.md §10).")
    dsub = p.add_subparsers(dest="drops_command", metavar="SUBCOMMAND", parser_class=type(p))
    f = dsub.add_parser("fit", help=FIT_HELP, description=FIT_HELP + ".")
    _common(f)
    f.add_argument("-o", "--output", metavar="FIT.json", help="write the fit (JSON) for --drops-fit")
    f.set_defaults(run=run_fit)
    n = dsub.add_parser("next", help=NEXT_HELP, description=NEXT_HELP + ".")
    _common(n)
    n.add_argument("--drops-fit", metavar="FIT.json", help="reuse this fit's inputs and window table")
    n.add_argument("--ball-mass", type=design_option("ball", "mass_g", "--ball-mass", bare_above=BALL_BARE_ABOVE_G), metavar="G",
                   help="mass of the next drop's ball (g or with its unit, as [ball] mass_g allows); default: the ball of the file's "
                   "last drop")
    n.add_argument("--ball-radius", type=design_option("ball", "radius_mm", "--ball-radius"), metavar="MM",
                   help="radius of the next drop's ball (mm or with its unit, as [ball] radius_mm allows)")
    n.set_defaults(run=run_next)
    p.set_defaults(run=_no_subcommand)


def _no_subcommand(args) -> int:
    from leaffab.errors import LeaffabError

    raise LeaffabError("drops: give a subcommand, fit or next (see 'leaffab drops --help')")


class _Steps:
    """The fit's steps and its simulated windows as the run's progress (:mod:`leaffab.progress`:
    a bar on a terminal, ``--progress-json`` lines, nothing with ``--quiet``)."""

    def __init__(self, progress):
        self.progress = progress
        self.text = "drops: simulating windows"

    def message(self, text: str) -> None:
        self.text = f"drops: {text}"
        self.progress(self.text)

    def windows(self, done: int, total: int) -> None:
        self.progress(f"{self.text}: windows", done, total)


def _inputs(args):
    """(design, the model inputs, the drops)."""
    from leaffab.dropfit.adapter import ModelInputs
    from leaffab.dropfit.runs import read_drops_input
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.errors import LeaffabError

    if args.jobs is not None and not (1 <= args.jobs <= 64):
        raise LeaffabError(f"--jobs: must be a whole number from 1 to 64, got {args.jobs}")
    design = common.load(args)
    drops = read_drops_input(args.drops_file)
    resolved = inputs_from_args(args, design)  # the calibration and loss factor exactly as window resolves them
    return design, ModelInputs.from_drop_inputs(design, resolved), drops


def _jobs(args) -> int:
    from leaffab.dropfit.table import default_jobs

    return args.jobs or default_jobs()


def _mm(v) -> str:
    return "none" if v is None else f"{v * 1000:.1f}"


def _band(b) -> str:
    if b is None:
        return ""
    lo, hi = b
    return f" (band {_mm(lo)} .. {'none up to the limit' if hi is None else _mm(hi)})"


def fit_summary(doc: dict, output: str | None) -> str:
    lines = [f"{doc['design']}: {doc['label']}, {doc['n_drops']} drops ({doc['drops']['file']})"]
    for name, p in doc["params"].items():
        lo, hi = p["interval"]
        ident = "identifiable" if doc["identifiable"][name] else "NOT identifiable (flat profile)"
        lines.append(f"  {name:<22} {p['value']:.4g}   95 % interval {lo:.4g} .. {hi:.4g}; default {p['default']:.4g}; "
                     f"{ident}")
    s_lo, s_hi = doc["scatter_interval_mm"]
    lines.append(f"  {'scatter s':<22} {doc['scatter_mm']:.1f} mm   95 % interval {s_lo:.1f} .. {s_hi:.1f} mm")
    lines.append(f"  {'log-likelihood':<22} {doc['log_likelihood']:.3f}")
    lines.append(f"  {'intervals cover':<22} {doc['interval_covers'].split('. ')[0]}; every input not fitted "
                 "held at its value (interval_covers in --json)")
    w = doc["window"]
    esc = (f"{_mm(w['h_escape_m'])} mm{_band(w['h_escape_band_m'])}" if w["h_escape_m"] is not None else
           f"none up to {_mm(w['escape_search_limit_m'])} mm")
    lines.append(f"  {'window':<22} h_trigger {_mm(w['h_trigger_m'])} mm{_band(w['h_trigger_band_m'])}, "
                 f"h_escape {esc} ({w['ball_mass_g']:g} g ball)")
    sel = doc["selection"]
    if "reason" in sel:
        lines.append(f"  {'input chosen':<22} {sel['reason']}")
    for text in doc["warnings"]:
        lines.append(f"  warning: {text}")
    if output:
        lines.append(f"  fit written to {output}")
    return "\n".join(lines)


def run_fit(args) -> int:
    from leaffab import atomic
    from leaffab.dropfit.runs import fit_document

    if args.output:
        common.require_suffix(args.output, (".json",), "-o")
    design, inputs, drops = _inputs(args)
    if args.output:  # refused now, not after a minute of simulation (atomic.write_text checks it again)
        atomic.check_targets([args.output], protect=common.inputs(args, design))
    steps = _Steps(common.progress(args))
    doc = fit_document(inputs, drops, param_names=tuple(args.param or ()), jobs=_jobs(args),
                       progress=steps.message, window_progress=steps.windows)
    if args.output:
        atomic.write_text(args.output, _json_text(doc), protect=common.inputs(args, design))
    if args.json:
        common.print_json(doc)
    else:
        print(fit_summary(doc, args.output))
    return 0


def _json_text(doc) -> str:
    import json

    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def run_next(args) -> int:
    from leaffab.dropfit.adapter import Ball
    from leaffab.dropfit.runs import next_document
    from leaffab.dropfit.use import read_fit

    design, inputs, drops = _inputs(args)
    fit = read_fit(args.drops_fit) if args.drops_fit else None
    ball = None
    if args.ball_mass is not None or args.ball_radius is not None:
        last = drops.drops[-1]
        ball = Ball(args.ball_mass or last.ball_mass_g or design.ball.mass_g,
                    args.ball_radius or last.ball_radius_mm or design.ball.radius_mm)
    steps = _Steps(common.progress(args))
    doc = next_document(inputs, drops, param_names=tuple(args.param or ()), fit_doc=None if fit is None else fit.doc,
                        ball=ball, jobs=_jobs(args), progress=steps.message, window_progress=steps.windows)
    if args.json:
        common.print_json(doc)
    else:
        print(f"{design.name}: drop next from {doc['next_height_mm']:.0f} mm ({doc['ball_mass_g']:g} g ball; fitted "
              f"inputs {', '.join(doc['params'])}, {doc['params_from']})")
        print(f"  why: {doc['reason']}")
        print(f"  method: {doc['method']}")
    return 0
