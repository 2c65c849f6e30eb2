"""``leaffab sweep``: evaluate every design of a SPEC.toml (grid or Latin hypercube over design
keys) on a local process pool or a Dask cluster, resumably, into one Parquet or CSV table; or draw
the maps of a results file (``--plot``)."""

from __future__ import annotations

from leaffab.commands import common

HELP = "evaluate a grid or Latin hypercube of designs (cuts, h*, window, leaf mass) into a Parquet/CSV table"


def register(sub) -> None:
    p = sub.add_parser("sweep", help=HELP, description=HELP + ", on a local process pool or a Dask cluster "
                       "(README: sweeps). A rerun computes only the rows missing from an earlier, interrupted or "
                       "finished, run. With a results file instead of a SPEC and --plot, draws its maps.")
    p.add_argument("spec", metavar="SPEC.toml|RESULTS", help="the sweep specification (base design, [grid] or [lhs]); "
                   "or, with --plot alone, a results file to draw")
    p.add_argument("-o", "--output", metavar="RESULTS.parquet|RESULTS.csv",
                   help="the results table; .parquet (needs pyarrow) or .csv")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local worker processes (default: the CPUs this process may use; 1 runs in this process)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this Dask cluster instead (needs dask.distributed: pip install 'leaffab[sweep]')")
    p.add_argument("--band", action="store_true",
                   help="also compute the band of both ends of each window (several windows per design)")
    common.add_calibration_arguments(p)
    common.add_drops_fit_argument(p)
    p.add_argument("--batch", type=int, default=None, metavar="N",
                   help="rows per checkpoint file (default 8): a killed run loses at most the unfinished ones")
    p.add_argument("--plot", metavar="FILE", help="draw the maps of the results (.png, .svg or .pdf)")
    p.add_argument("--axes", metavar="KEY,KEY", help="the swept keys on the maps' x and y axes (default: the first two)")
    p.add_argument("--json", action="store_true", help="print what the run did as JSON")
    p.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from leaffab.errors import LeaffabError
    from leaffab.sweep import store

    source = Path(args.spec)
    plot_fmt = None
    if args.plot:
        from leaffab.plots.output import FORMATS

        plot_fmt = common.require_suffix(args.plot, tuple("." + f for f in FORMATS), "--plot").suffix.lower()[1:]
    if source.suffix.lower() in store.SUFFIXES:
        if not args.plot or args.output:
            raise LeaffabError(f"{source}: a results file; draw it with --plot FILE (no -o), or give a SPEC.toml to run")
        return _plot(args, source, plot_fmt)
    if not args.output:
        raise LeaffabError("-o: give the results file (RESULTS.parquet or RESULTS.csv)")
    output = Path(args.output)
    store.table_format(output)
    if args.workers is not None and args.workers < 1:
        raise LeaffabError(f"--workers {args.workers}: expected at least 1")
    if args.batch is not None and args.batch < 1:
        raise LeaffabError(f"--batch {args.batch}: expected at least 1 row per checkpoint")
    if args.scheduler is not None and args.workers is not None:
        raise LeaffabError("--scheduler and --workers exclude each other (the cluster has its own workers)")
    if args.scheduler is not None and not args.scheduler.strip():
        raise LeaffabError("--scheduler: the address is empty; give tcp://HOST:PORT")

    from leaffab.design import load_design
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.sweep.engine import available_cpus
    from leaffab.sweep.evaluate import from_drop_inputs, inputs_for_keys
    from leaffab.sweep.run import DEFAULT_BATCH, run_sweep
    from leaffab.sweep.spec import read_spec

    spec = read_spec(source)
    base = load_design(spec.base_path)
    # a drops fit (--drops-fit, else the base's [dynamics] drops_fit) puts its values into the base
    # design of every row (a swept key still overrides them) and its intervals into the band
    from dataclasses import replace

    from leaffab.dropfit.use import fitted_drop_inputs
    from leaffab.sweep.keys import with_values

    fitted_base, fit = common.drops_fit(args, base)
    inputs = inputs_for_keys(from_drop_inputs(fitted_drop_inputs(inputs_from_args(args, fitted_base), fit),
                                              band=args.band), spec.columns, fit=fit, where=f"{source}: swept key")
    if fit is not None:
        spec = replace(spec, base_data=with_values(spec.base_data, fit.values))
    workers = args.workers if args.workers is not None else available_cpus()
    protect = (source, *common.inputs(args, base))
    if args.plot:  # refused now if it is an input, not after the sweep
        from leaffab import atomic

        atomic.check_target(args.plot, protect + (output,))
    where = args.scheduler or (f"{workers} local worker{'s' if workers > 1 else ''}")
    outcome = run_sweep(spec, inputs, output, workers=workers, scheduler=args.scheduler,
                        batch=args.batch or DEFAULT_BATCH, protect=protect,
                        progress=lambda done, total: _progress(common.progress(args), done, total, where))
    if args.plot:
        _draw(outcome.rows, spec.columns, args, plot_fmt, protect=protect + (output,))
    doc = {"output": str(output), "rows": len(outcome.rows), "computed": outcome.computed, "reused": outcome.reused,
           "internal_errors": outcome.internal_errors, "cuts": sum(1 for r in outcome.rows if r["cuts"]),
           "columns": [name for name, _ in outcome.columns], "plot": args.plot}
    if fit is not None:
        doc["drops_fit"] = fit.label_json()
    if args.json:
        common.print_json(doc)
    else:
        if fit is not None:
            print(f"{source}: drop-model inputs {fit.summary()}")
        print(f"{source}: {doc['rows']} rows ({outcome.computed} evaluated now on {where}, {outcome.reused} from an "
              f"earlier run), {doc['cuts']} cut -> {output}" + (f"; maps -> {args.plot}" if args.plot else ""))
    if outcome.internal_errors:
        import sys

        print(f"leaffab: note: {outcome.internal_errors} rows met an internal error (their 'note' column says which); "
              "please report it", file=sys.stderr)
    return 0


def _progress(report, done: int, total: int, where: str) -> None:
    """The sweep's count as the run's progress (:mod:`leaffab.progress`: a bar with count, elapsed
    and remaining time on a terminal)."""
    report(f"sweep: designs evaluated on {where}", done, total or None)


def _plot(args, results, fmt) -> int:
    from leaffab.sweep.store import read_table

    rows, _ = read_table(results)
    swept = _swept_columns(rows)
    _draw(rows, swept, args, fmt, protect=(results,))
    print(f"{results}: maps of {len(rows)} rows -> {args.plot}")
    return 0


def _swept_columns(rows) -> tuple[str, ...]:
    from leaffab.sweep.evaluate import RESULT_COLUMNS

    if not rows:
        return ()
    fixed = {"row", "row_id"} | {name for name, _ in RESULT_COLUMNS}
    return tuple(k for k in rows[0] if k not in fixed)


def _draw(rows, swept, args, fmt, *, protect) -> None:
    from leaffab import atomic
    from leaffab.sweep.plot import sweep_maps

    axes = None
    if args.axes:
        axes = tuple(a.strip() for a in args.axes.split(","))
    atomic.write_bytes(args.plot, sweep_maps(list(rows), tuple(swept), axes=axes, fmt=fmt), protect=protect)
