"""Time the drop model against its targets (docs/model.md §9):

- one centred drop of the prototype < 0.1 s in-process once the model is built;
- ``leaffab window`` < 2 s as a whole process; ``leaffab window --band`` < 15 s;
- ``build`` with the window < 6 s (this prints the window's part of it: the model, the window and
  the paper's verdict as ``build`` runs them; the rest of build is the report's other sections);
- the work of one drop (force evaluations, against the bound ``MAX_EVALUATIONS``) and the one fit of
  the design's test file ``report`` makes (it used to make two).

Run: python benchmarks/bench_drop.py
Prints wall and CPU times (the machine may be shared: CPU time is the one to compare).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time

from leaffab.design import load_design
from leaffab.dynamics.answer import inputs_from_design, report_window
from leaffab.dynamics.model import drop_model
from leaffab.dynamics.simulate import MAX_EVALUATIONS, simulate_drop
from leaffab.prediction.calibrated import design_calibration, from_cal_json
from leaffab.resources import template_path


def best_of(fn, repeats=5):
    wall = cpu = math.inf
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, out


def process(*args):
    t0 = time.perf_counter()
    c0 = os.times()
    subprocess.run([sys.executable, "-m", "leaffab", *args], check=True, stdout=subprocess.DEVNULL)
    c1 = os.times()
    return time.perf_counter() - t0, (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system)


if __name__ == "__main__":
    design = load_design(template_path("paper-prototype"))
    result = design_calibration(design)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    wall, cpu, model = best_of(lambda: drop_model(design, cal, loss_factor=result.loss.value), repeats=3)
    print(f"model (tables of both branches, rest state, bounds)  best {wall:.3f} s wall, {cpu:.3f} s CPU")
    for h in (0.4, 0.6, 1.0):
        wall, cpu, r = best_of(lambda: simulate_drop(model, h, sample_dt=None))
        print(f"one centred drop from {h:.1f} m ({r.outcome:<15}) best {wall:.3f} s wall, {cpu:.3f} s CPU "
              f"(target < 0.1 s); {r.work['evaluations']} force evaluations, {r.work['steps']} steps "
              f"(work bound {MAX_EVALUATIONS})")
    wall, cpu, r = best_of(lambda: simulate_drop(model, 0.6))
    print(f"the same from 0.6 m with its time series             best {wall:.3f} s wall, {cpu:.3f} s CPU")
    wall, cpu, _ = best_of(lambda: report_window(design, inputs_from_design(design, cal, result)), repeats=2)
    print(f"build's part: model + window + paper verdict         best {wall:.2f} s wall, {cpu:.2f} s CPU "
          "(target: build with it < 6 s)")
    from leaffab.prediction.calibrated import design_calibration as fit

    wall, cpu, _ = best_of(lambda: fit(design), repeats=3)
    print(f"one fit of the design's test file (report saves one)  best {wall:.3f} s wall, {cpu:.3f} s CPU")
    wall, cpu = process("window", str(template_path("paper-prototype")))
    print(f"leaffab window (whole process)                       {wall:.2f} s wall, {cpu:.2f} s CPU (target < 2 s)")
    wall, cpu = process("window", str(template_path("paper-prototype")), "--band")
    print(f"leaffab window --band (whole process)                {wall:.2f} s wall, {cpu:.2f} s CPU (target < 15 s)")
