"""``drops fit`` and ``drops next`` as library calls: the drops, the model inputs and the options in,
the FIT.json and ``drops next --json`` objects out (docs/model.md §10)."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from leaffab.dropfit.adapter import Ball, ModelInputs, check_balls, current_values, design_ball
from leaffab.dropfit.likelihood import SCATTER_MAX_MM, SCATTER_MIN_MM, DropData, Likelihood
from leaffab.dropfit.params import BY_NAME, PARAMS, lookup
from leaffab.dropfit.table import WindowSource, table_from_json
from leaffab.errors import LeaffabError

MIN_DROPS = 3
NEXT_POINTS = 4
"""Evenly spaced values of one input that ``drops next`` without a fit simulates (plus its current value
and the default choice's)."""
FIT_KIND = "leaffab drops fit"
METHOD = ("maximum likelihood of an ordinal probit model: P(no_trigger | h) = Phi((h_trigger - h) / s), "
          "P(trigger_no_hold | h) = 1 - Phi((h_escape - h) / s), P(grasp | h) the rest, with h_trigger and "
          "h_escape simulated for each drop's ball at the fitted inputs and the scatter s fitted as a nuisance "
          "(docs/model.md §10)")
INTERVAL_METHOD = ("profile likelihood: the values whose profile log-likelihood (the other fitted inputs and s "
                   "maximised out) lies within chi2_1(0.95) / 2 = 1.92 of the maximum (docs/model.md §10)")
INTERVAL_COVERS = ("the uncertainty these drops leave in the fitted inputs within the drop model: their scatter s "
                   "(fitted, not known) and their number. Every input not fitted is held at its value (the "
                   "calibration's stiffness, rest angle and loss factor, the ball, plate and layer inputs not named "
                   "in params), so their uncertainty is not in it, nor is the model's own form (rigid panels, the "
                   "uniform mode, a centred ball: docs/model.md §9). 95 % is the asymptotic chi2_1 level; the "
                   "plausible range cuts the interval off where it reaches it. For the window's band over every "
                   "input, the fitted ones over these intervals: leaffab window --band --drops-fit FIT.json")
IDENTIFIABLE_CRITERION = ("the profile log-likelihood falls more than 1.92 below its maximum somewhere in the "
                          "plausible range (the drops exclude part of the range at 95 %); false: the profile is flat")
LABEL = "drop-model inputs fitted to the user's drops (leaffab drops fit)"


@dataclass(frozen=True)
class DropsInput:
    """The drops of a run and where they came from."""

    drops: tuple
    path: Path | None
    sha256: str | None
    synthetic: bool


def read_drops_input(path) -> DropsInput:
    from leaffab.prediction.drops import read_drops_file

    p = Path(path)
    drops, synthetic = read_drops_file(p, min_drops=MIN_DROPS)
    return DropsInput(drops, p, hashlib.sha256(p.read_bytes()).hexdigest(), synthetic)


def _model_source_digest() -> str:
    """SHA-256 of the drop model's code: a table from another version of the model is not reused."""
    import leaffab
    from leaffab import dynamics

    h = hashlib.sha256(leaffab.__version__.encode())
    for f in sorted(Path(dynamics.__file__).parent.glob("*.py")) + [Path(__file__).with_name("adapter.py")]:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def fingerprint(inputs: ModelInputs, names) -> str:
    """What the window ends depend on, hashed: the design as written, the calibration, the loss
    factor, the model's code and the fitted inputs with their ranges."""
    from leaffab.design import dump_design

    d = inputs.design
    body = {"design": dump_design(d), "calibration": None if inputs.calibration is None else
            inputs.calibration.to_json_dict(), "loss_factor": inputs.loss_factor, "model": _model_source_digest(),
            "params": [[n, BY_NAME[n].lo, BY_NAME[n].hi] for n in names]}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


def _drops_json(di: DropsInput) -> dict:
    return {"file": None if di.path is None else di.path.name, "sha256": di.sha256, "synthetic": di.synthetic,
            "rows": [{"line": d.line, "height_mm": d.height_mm, "outcome": d.outcome, "ball_mass_g": d.ball_mass_g,
                      "ball_radius_mm": d.ball_radius_mm} for d in di.drops]}


def _choose_params(source, data, design, names, progress):
    from leaffab.dropfit.select import choose

    if names:
        return lookup(names), None, {}
    progress("choosing the input the drops inform most")
    choice = choose(source, data, design_ball(design))
    p = BY_NAME[choice.chosen]
    # the value the choice simulated becomes a node of the table
    from leaffab.dropfit.select import step_point

    v0 = next(s.value for s in choice.scores if s.name == p.name)
    anchors = {p.name: [step_point(p, v0)]}
    return (p,), choice, anchors


def _balls_named(di: DropsInput, design, extra: Ball | None = None, extra_origin: str = "") -> list:
    """Every ball a run simulates, with where it came from (for :func:`~leaffab.dropfit.adapter.check_balls`)."""
    out = [(design_ball(design), f"{design.source or design.name}: [ball] mass_g, radius_mm")]
    for d in di.drops:
        if d.ball_mass_g is not None or d.ball_radius_mm is not None:
            b = Ball(d.ball_mass_g if d.ball_mass_g is not None else design.ball.mass_g,
                     d.ball_radius_mm if d.ball_radius_mm is not None else design.ball.radius_mm)
            out.append((b, f"{di.path}: line {d.line}: ball_mass_g, ball_radius_mm"))
    if extra is not None:
        out.append((extra, extra_origin))
    first: dict = {}
    for b, origin in out:
        first.setdefault(b, (b, origin))
    return list(first.values())


def fit_document(inputs: ModelInputs, di: DropsInput, *, param_names=(), jobs: int = 1,
                 progress=lambda msg: None, window_progress=None) -> dict:
    """The FIT.json object (keys fixed by docs/model.md §10 and the README)."""
    from leaffab.dropfit.fit import fit, out_of_order
    from leaffab.dropfit.window import fitted_window

    design = inputs.design
    check_balls(inputs, _balls_named(di, design), tuple(param_names) or default_param_names())
    data = DropData.from_drops(di.drops, design)
    source = WindowSource(inputs, jobs=jobs, progress=window_progress)
    params, choice, anchors = _choose_params(source, data, design, param_names, progress)
    ball0 = design_ball(design)
    defaults = current_values(inputs, ball0, [p.name for p in params])
    result = fit(source, data, params, defaults, anchors=anchors, extra_balls=(ball0,), progress=progress)
    progress("simulating the window at the fitted values")
    windows = [fitted_window(source, result, b) for b in dict.fromkeys((ball0,) + data.balls)]
    main = windows[0]
    warnings = list(result.warnings)
    if main.ends.h_escape_m is None:
        warnings.append(f"at the fitted values the model finds no escape below its search limit "
                        f"({main.ends.escape_limit_m * 1000:.0f} mm): h_escape is null (taken as infinite in the fit)")
    if di.synthetic:
        warnings.insert(0, "the drop-test file says its data are SYNTHETIC: these fitted values describe no real leaf")
    if inputs.calibration_synthetic:
        warnings.append("the calibration comes from SYNTHETIC data: the fitted values make up for its made-up numbers "
                        "too")
    pairs = out_of_order(data)
    doc = {
        "kind": FIT_KIND,
        "label": LABEL + ("; SYNTHETIC drops" if di.synthetic else ""),
        "design": design.name,
        "params": {f.param.name: {"value": f.value, "interval": list(f.interval), "default": f.default,
                                  "unit": f.param.unit, "range": [f.param.lo, f.param.hi],
                                  "range_source": f.param.range_source,
                                  "interval_pieces": [list(p) for p in f.pieces]} for f in result.params},
        "scatter_mm": result.scatter_mm,
        "scatter_interval_mm": list(result.scatter_interval_mm),
        "log_likelihood": result.log_likelihood,
        "n_drops": data.n,
        "identifiable": {f.param.name: f.identifiable for f in result.params},
        "window": main.to_json_dict(),
        "windows_by_ball": [w.to_json_dict() for w in windows] if len(windows) > 1 else [],
        "warnings": warnings,
        "out_of_order": {"pairs": len(pairs), "largest": [
            {"lower_line": data.lines[i], "higher_line": data.lines[j], "gap_mm": g} for g, i, j in pairs[:20]]},
        "selection": choice.to_json_dict() if choice is not None else {"chosen": "given with --param"},
        "method": METHOD,
        "interval_method": INTERVAL_METHOD,
        "interval_covers": INTERVAL_COVERS,
        "identifiable_criterion": IDENTIFIABLE_CRITERION,
        "scatter_range_mm": [SCATTER_MIN_MM, SCATTER_MAX_MM],
        "interpolation_check_mm": _finite(result.interpolation_check_mm),
        "windows_simulated": source.simulated,
        "drops": _drops_json(di),
        "model_inputs": {"calibration": None if inputs.calibration is None else inputs.calibration.to_json_dict(),
                         "loss_factor": inputs.loss_factor, "loss_factor_source": inputs.loss_source},
        "calibration_synthetic": inputs.calibration_synthetic,
        "fingerprint": fingerprint(inputs, [p.name for p in params]),
        "table": result.table.to_json_dict(),
    }
    return doc


def next_document(inputs: ModelInputs, di: DropsInput, *, param_names=(), fit_doc: dict | None = None,
                  ball: Ball | None = None, jobs: int = 1, progress=lambda msg: None, window_progress=None) -> dict:
    """The ``drops next --json`` object: ``next_height_mm`` and ``reason`` (and how they were found)."""
    from leaffab.dropfit.nextdrop import next_drop
    from leaffab.dropfit.table import grid_points_per_axis, initial_axis, tabulate

    design = inputs.design
    data = DropData.from_drops(di.drops, design)
    if ball is None:
        last = di.drops[-1]
        ball = Ball(last.ball_mass_g or design.ball.mass_g, last.ball_radius_mm or design.ball.radius_mm)
        origin = f"{di.path}: line {last.line}: ball_mass_g, ball_radius_mm"
    else:
        origin = "--ball-mass, --ball-radius"
    names = tuple(fit_doc["params"]) if fit_doc is not None else (tuple(param_names) or default_param_names())
    check_balls(inputs, _balls_named(di, design, ball, origin), names)
    source = WindowSource(inputs, jobs=jobs, progress=window_progress)
    reuse = None
    if fit_doc is not None:
        names = tuple(fit_doc["params"])
        if param_names and tuple(param_names) != names:
            raise LeaffabError(f"--param {' '.join(param_names)} differs from the fit's inputs {' '.join(names)}")
        table = table_from_json(fit_doc["table"])
        if fit_doc.get("fingerprint") == fingerprint(inputs, names) and set(data.balls + (ball,)) <= set(table.balls):
            reuse = table
        params = lookup(names)
        choice_note = "the fit's inputs"
    else:
        params, choice, anchors = _choose_params(source, data, design, param_names, progress)
        choice_note = "chosen as drops fit chooses them" if choice is not None else "given with --param"
    if reuse is None:  # the nodes drops fit starts from (its default and, if it chose, the choice's values)
        anchors_ = {} if fit_doc is not None else anchors
        defaults = current_values(inputs, design_ball(design), [p.name for p in params])
        # coarser than the fit's (4 values, not 6): the design needs the ends' spread, not their last mm
        axes = [initial_axis(p.lo, p.hi, points=NEXT_POINTS, anchors=[defaults[p.name], *anchors_.get(p.name, ())])
                if len(params) == 1 else np.linspace(p.lo, p.hi, grid_points_per_axis(len(params))) for p in params]
        progress("simulating the window over the inputs' ranges")
        reuse = tabulate(source, tuple(p.name for p in params), axes, tuple(dict.fromkeys(data.balls + (ball,))))
    lik = Likelihood(reuse, data)
    nd = next_drop(lik, params, ball)
    out = nd.to_json_dict(ball)
    out["params"] = [p.name for p in params]
    out["params_from"] = choice_note
    out["n_drops"] = data.n
    out["windows_simulated"] = source.simulated
    out["table_reused_from_fit"] = fit_doc is not None and source.simulated == 0
    if di.synthetic:
        out["reason"] += " (the drop-test file says its data are SYNTHETIC)"
    return out


def default_param_names() -> tuple[str, ...]:
    return tuple(p.name for p in PARAMS)
