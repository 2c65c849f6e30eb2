"""The paper's one recorded drop against the drop model (docs/model.md §9, "The paper's drop").

The paper's prototype grasped the ball from 360 mm (paper, Fig. DropTest b). When that height lies
below the model's trigger band, :func:`solve_for_paper` asks of every input that could explain the
difference, one at a time and with nothing else changed: which value would let a 360 mm drop
trigger, and does that value lie inside the range the input can plausibly take? The inputs are the
drop model's own (crease loss factor, tip friction, ball and plate restitution, ball modulus, the
layers' densities) and the crease's: the calibration's stiffness per width and rest angle, and the
PET's effective width w_eff (equivalently its cuts, or the gap between them). No default moves.

Each value is found by bisection on "a 360 mm drop triggers" between the model as it stands (which
does not trigger) and the end of a wide search bracket that does. The effective width needs no
simulation of its own: a PET crease's stiffness is ``k = kappa_per_width * w_eff`` exactly
(docs/model.md §6), so w_eff must change by the stiffness's factor; the cut rule then says which cut
count reaches it, and that laminate, re-cut with the gap that gives it, is dropped on once to check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from leaffab.dynamics import defaults as D

PAPER_DROP_M = 0.360
"""The paper's one recorded drop of its prototype: 360 mm, grasped (paper, Fig. DropTest b)."""

ITERATIONS = 12
"""Bisection steps per input: 1/4096 of its search bracket, finer than the three digits reported."""

SYNTHETIC_NOTE = ("the bundled test data are SYNTHETIC, so this standard error is that of a made-up fit; a real "
                  "test's specimen-to-specimen spread is not known here and may well be larger")


@dataclass(frozen=True)
class Candidate:
    """One input that could explain the paper's drop: its value in the model, the bracket searched,
    the range it can plausibly take (and what that range covers), and the model with a value."""

    key: str
    label: str
    unit: str
    base: float
    search: tuple[float, float]
    plausible: tuple[float, float] | None
    covers: str
    model: object  # value -> DropModel (or raises NotBistableError)
    stderr: float | None = None


def is_paper_prototype(design) -> bool:
    """The paper's prototype and ball, to which its 360 mm drop applies (n, L1, L2, ball mass)."""
    p = design.pattern
    return (p.n_cell, p.L1_mm, p.L2_mm, design.ball.mass_g, design.ball.radius_mm) == (5, 70.0, 30.0, 22.3, 35.0)


def verdict(doc: dict) -> str:
    """Where the paper's 360 mm grasp falls against the window and its band."""
    ht = doc["h_trigger_m"]
    if ht is None:
        return "the paper's 360 mm drop grasped, but no drop triggers in the model"
    h = PAPER_DROP_M
    band = doc.get("h_trigger_band_m")
    he = doc["h_escape_m"]
    if h < ht:
        where = "below the simulated trigger height"
        if band is not None:
            where += " and below its band" if h < band[0] else ", inside its band"
    elif he is not None and h >= he:
        where = "above the simulated escape height"
    else:
        where = "inside the simulated window"
    return f"the paper's 360 mm grasp lies {where}"


def escape_statement(doc: dict) -> str:
    """What the model says of the escapes the paper saw above its grasping heights, and why."""
    limit = doc["escape_search_limit_m"] * 1000
    if doc["h_escape_m"] is not None:
        return (f"The paper saw drops that triggered but lost the ball; the model's ball escapes from "
                f"{doc['h_escape_m'] * 1000:.0f} mm.")
    text = (f"The paper also saw drops that triggered the grasp but lost the ball (paper, Supplementary Movie S1). "
            f"The model finds no such escape up to its search limit of {limit:.0f} mm, and that is a limitation, not a "
            "prediction: the model is axisymmetric. The ball moves on the leaf's axis only and every cell closes at "
            "once, so the closing panels push the ball straight up and it settles back into the cup unless it is "
            "thrown clear above the rim (which counts as an escape, and which no drop up to the limit does). A real "
            "drop is never exactly centred and the cells never close exactly together, so the ball is pushed sideways "
            "and can roll out over the rim; the model cannot show that (an off-centre drop, drop --offset-mm, is the "
            "nearest it gets). Treat the upper end of the window as unknown, not as safe.")
    found = [r for r in doc.get("sensitivity", []) if r.get("h_escape_m") is not None]
    if found:
        low = min(found, key=lambda r: r["h_escape_m"])
        text += (f" Of the band's one-at-a-time runs, {len(found)} of {len(doc['sensitivity'])} let the ball escape; "
                 f"the lowest escape is from {low['h_escape_m'] * 1000:.0f} mm ({low['input']} {low['change']}).")
    return text


def _calibration(inputs, design):
    """The PET spring the drop model uses: the calibration, else the design's own (no error)."""
    if inputs.calibration is not None:
        return inputs.calibration
    if not design.pet.creases:
        return None
    from leaffab.errors import LeaffabError
    from leaffab.prediction.design_pet import design_pet_values

    try:
        return design_pet_values(design)
    except LeaffabError:
        return None  # a PET crease given by kappa per crease: no stiffness per width to solve for


def candidates(design, inputs, base_model, build) -> list[Candidate]:
    """Every input that could explain the paper's drop (module docstring). ``build(inputs, **kw)``
    makes a model (:func:`leaffab.dynamics.answer.build_model` with the shared tables)."""
    from leaffab.dynamics.window import calibration_error

    lo_l, hi_l = inputs.loss_range
    loss_covers = ("the guessed range, as the loss factor is fitted to SYNTHETIC data" if inputs.synthetic else
                   "its fit +-1.96 standard errors" if inputs.loss_factor is not None else "the guessed range")
    out = [Candidate("loss_factor", "crease loss factor", "", base_model.loss_factor, (0.0, 0.95), (lo_l, hi_l),
                     loss_covers, lambda x: build(inputs, loss_factor=x))]
    for inp, key, label, search, base in (
            (D.PLATE_FRICTION, "friction", "tip friction", (0.0, 1.0), base_model.friction),
            (D.BALL_RESTITUTION, "restitution", "ball restitution", (0.0, 1.0), base_model.restitution),
            (D.PLATE_RESTITUTION, "plate_restitution", "leaf-plate restitution", (0.0, 1.0),
             base_model.plate_restitution),
            (D.BALL_MODULUS, "modulus_MPa", "ball modulus", (0.02, 20.0), base_model.modulus_MPa)):
        out.append(Candidate(key, label, inp.unit, base, search, (inp.low, inp.high),
                             "its stated range" + (" (a GUESS)" if inp.guess else ""),
                             lambda x, key=key: build(inputs, **{key: x})))
    p = D.PAPER_DENSITY
    out.append(Candidate("density_scale", "layer densities (one factor for all)", "", 1.0, (0.1, 3.0),
                         (p.low / p.value, p.high / p.value),
                         f"the card's range {p.low:g}-{p.high:g} kg/m^3 (the card is most of the leaf's mass)",
                         lambda x: build(inputs, density_scale=x)))
    cal = _calibration(inputs, design)
    if cal is not None:
        from leaffab.prediction.threshold import Z95

        given = inputs.calibration is not None
        for key, attr, label, unit, search in (
                ("kappa_per_width", "kappa_per_width", "PET stiffness per width", "N*mm/rad/mm",
                 (0.1 * cal.kappa_per_width, 2.0 * cal.kappa_per_width)),
                ("rest_angle_deg", "rest_angle_deg", "PET rest angle", "deg",
                 (max(1.0, cal.rest_angle_deg - 40.0), min(179.0, cal.rest_angle_deg + 40.0)))):
            v = getattr(cal, attr)
            err = calibration_error(cal, attr) if given else 0.0
            plausible = (v - Z95 * err, v + Z95 * err) if err > 0 else None
            covers = ("the fit +-1.96 standard errors" + ("; " + SYNTHETIC_NOTE if inputs.synthetic else "")
                      if err > 0 else "none: the design's own value, without a standard error")
            out.append(Candidate(key, label, unit, v, search, plausible, covers,
                                 lambda x, attr=attr: build(replace(inputs, calibration=replace(cal, **{attr: x}))),
                                 stderr=err if err > 0 else None))
    return out


def solve_alone(triggers, base: float, search: tuple[float, float], *, iterations: int = ITERATIONS):
    """(value, "below" | "above") nearest ``base`` at which ``triggers`` turns true, by bisection
    between ``base`` (false there) and the end of ``search`` that triggers (the lower end first
    when both do and it is nearer in ratio); (None, None) when neither end triggers."""
    lo, hi = search
    ends = [(x, side) for x, side in ((lo, "below"), (hi, "above")) if x != base and triggers(x)]
    if not ends:
        return None, None
    x_end, side = min(ends, key=lambda e: abs(math.log(e[0] / base)) if e[0] > 0 and base > 0 else abs(e[0] - base))
    a, b = base, x_end  # triggers(a) false, triggers(b) true
    for _ in range(iterations):
        mid = 0.5 * (a + b)
        if triggers(mid):
            b = mid
        else:
            a = mid
    return 0.5 * (a + b), side


def _row(c: Candidate, needed, side) -> dict:
    row = {"input": c.key, "label": c.label, "unit": c.unit, "default": c.base, "needed": needed,
           "triggers_when": side, "searched": list(c.search),
           "plausible_range": None if c.plausible is None else list(c.plausible), "range_covers": c.covers,
           "inside_range": None if needed is None or c.plausible is None
           else bool(c.plausible[0] <= needed <= c.plausible[1])}
    if c.stderr is not None and needed is not None:
        row["standard_errors"] = (needed - c.base) / c.stderr
    return row


def solve_for_paper(design, inputs, *, build, progress=lambda msg: None) -> list[dict]:
    """For each input of :func:`candidates` alone, the value at which a 360 mm drop just triggers
    and whether it lies in its plausible range (``needed`` None: no value in the bracket searched
    does), then the PET's effective width from the stiffness's row (:func:`width_row`). ``build``
    is :func:`leaffab.dynamics.answer.build_model` with the caller's shared tables. Empty when a
    360 mm drop already triggers."""
    from leaffab.dynamics.simulate import simulate_drop
    from leaffab.prediction.threshold import NotBistableError

    def drop_triggers(model) -> bool:
        return simulate_drop(model, PAPER_DROP_M, stop_at="trigger", sample_dt=None, rtol=1e-7).outcome == "triggered"

    base_model = build(inputs)
    if drop_triggers(base_model):
        return []
    rows = []
    for c in candidates(design, inputs, base_model, build):
        progress(f"paper's drop: solving for the {c.label}")

        def triggers(x, c=c):
            try:
                return drop_triggers(c.model(x))
            except NotBistableError:
                return False  # no second stable state: nothing to snap into
        needed, side = solve_alone(triggers, c.base, c.search)
        rows.append(_row(c, needed, side))
    kappa = next((r for r in rows if r["input"] == "kappa_per_width"), None)
    if kappa is not None:
        progress("paper's drop: the PET's effective width and its cuts")
        rows.append(width_row(design, inputs, kappa, drop_triggers))
    return rows


def width_row(design, inputs, kappa: dict, drop_triggers) -> dict:
    """The PET's effective width a 360 mm drop needs: ``w_eff`` times the stiffness factor the
    ``kappa`` row found (``k = kappa_per_width * w_eff``, docs/model.md §6), its plausible range
    (the laminate as cut, less one laser kerf per cut for cuts made without kerf compensation), and
    the cut rule's answer: the fewest cuts of ``[pet] cut_length_mm`` on the covered length that
    reach it, the largest gap that gives them, and whether that laminate, re-cut, lets a 360 mm
    drop trigger (one simulated drop)."""
    from leaffab.asbuilt import solve
    from leaffab.design.loader import with_pet_gap
    from leaffab.dynamics.answer import build_model

    ab = inputs.as_built
    perfs = list(ab.springs.perforations.values())
    w = sum(p.w_eff_mm for p in perfs) / len(perfs)
    m0 = max(p.n_cuts for p in perfs)
    kerf = design.fabrication.kerf_mm
    plausible = (w - m0 * kerf, w)
    row = {"input": "pet_w_eff_mm", "label": "PET effective width per crease", "unit": "mm", "default": w,
           "needed": None, "triggers_when": kappa["triggers_when"], "searched": None,
           "plausible_range": list(plausible),
           "range_covers": (f"the laminate as cut ({m0} {'cut' if m0 == 1 else 'cuts'} of {design.pet.cut_length_mm:g} mm, gap "
                            f"{design.pet.gap_mm:g} mm), less one {kerf:g} mm kerf per cut for cuts made without "
                            "kerf compensation"),
           "inside_range": None}
    if kappa["needed"] is None:
        return row
    needed = w * kappa["needed"] / kappa["default"]
    row["needed"] = needed
    row["inside_range"] = bool(plausible[0] <= needed <= plausible[1])
    c = design.pet.cut_length_mm
    covered = min(p.covered_length_mm for p in perfs)
    if c <= 0 or needed >= w:
        return row
    cuts = math.ceil((covered - needed) / c - 1e-9)
    gap = covered / cuts - c if cuts > 0 else math.inf
    row["cuts"] = {"count": cuts, "cut_length_mm": c, "gap_max_mm": gap, "covered_length_mm": covered,
                   "design_count": m0, "design_gap_mm": design.pet.gap_mm}
    if not (cuts > 0 and gap > 0):
        return row
    from leaffab.errors import LeaffabError
    from leaffab.prediction.threshold import NotBistableError

    try:
        tuned = with_pet_gap(design, round(gap * 0.999, 3))  # just inside the gap range of that cut count
        ab2 = solve(tuned)
        model = build_model(tuned, replace(inputs, as_built=ab2))
        row["cuts"]["gap_checked_mm"] = tuned.pet.gap_mm
        row["cuts"]["cuts_as_cut"] = max(p.n_cuts for p in ab2.springs.perforations.values())
        row["cuts"]["triggers_at_360mm"] = drop_triggers(model)
    except (LeaffabError, NotBistableError) as exc:
        row["cuts"]["check_failed"] = str(exc)
    return row


def conclusion(rows: list[dict], *, synthetic: bool) -> str:
    """The verdict in plain words: which inputs could explain the paper's drop inside their
    plausible ranges, and how far outside the others would have to go."""
    inside = [r for r in rows if r.get("inside_range")]
    outside = [r for r in rows if r["needed"] is not None and r.get("inside_range") is not True]
    never = [r for r in rows if r["needed"] is None and r["input"] != "pet_w_eff_mm"]
    parts = []
    if inside:
        parts.append("Inside its plausible range, " + "; ".join(f"the {r['label']} at {_value(r)}" for r in inside)
                     + (" would" if len(inside) == 1 else " would each") + " let a 360 mm drop trigger.")
    else:
        parts.append("No input alone, inside its plausible range, lets a 360 mm drop trigger.")
    if outside:
        parts.append("These would, outside it: " + "; ".join(f"the {r['label']} at {_value(r)} ({_how_far(r)})"
                                                             for r in outside) + ".")
    if never:
        parts.append("No value of the " + ", ".join(r["label"] for r in never) + " in the brackets searched would.")
    if synthetic:
        parts.append("The calibration comes from the bundled SYNTHETIC data, so its standard errors are those of a "
                     "made-up fit: a real test of the paper's PET could move its stiffness and rest angle further.")
    parts.append("No default was moved.")
    return " ".join(parts)


def _value(r: dict) -> str:
    unit = f" {r['unit']}" if r["unit"] else ""
    return f"{r['needed']:.3g}{unit} instead of {r['default']:.3g}{unit}"


def _how_far(r: dict) -> str:
    if "standard_errors" in r:
        return f"{r['standard_errors']:+.0f} standard errors of the fit"
    text = "no plausible range" if r["plausible_range"] is None else \
        "plausible {:.3g}-{:.3g}".format(*r["plausible_range"])
    cuts = r.get("cuts")
    if cuts:
        text += (f"; {cuts['count']} cuts of {cuts['cut_length_mm']:g} mm per crease instead of "
                 f"{cuts['design_count']}, a gap of at most {cuts['gap_max_mm']:.2f} mm instead of "
                 f"{cuts['design_gap_mm']:g} mm")
        if "triggers_at_360mm" in cuts:
            text += (f", and that laminate re-cut with a {cuts['gap_checked_mm']:g} mm gap "
                     + ("does" if cuts["triggers_at_360mm"] else "does not") + " trigger from 360 mm")
    return text
