"""Time the sweep engine and the design search (targets: one design evaluated, i.e. the cut check,
the landscape and the window without band, under 3 s of CPU on the prototype's size; 2 workers at
least 1.7 times the throughput of 1; ``design-for`` with default settings under 10 min on 2 cores,
saying how many designs it evaluated).

Run: python benchmarks/bench_sweep.py [--skip-design-for]
Prints wall and CPU times. The machine may be shared: CPU time is the one to compare for one design;
the throughput ratio is wall time and needs two idle cores, so the load average is printed with it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace


def _inputs():
    from leaffab.design import load_design
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.resources import template_path
    from leaffab.sweep.evaluate import from_drop_inputs

    design = load_design(template_path("paper-prototype"))
    return design, from_drop_inputs(inputs_from_args(SimpleNamespace(calibration=None, no_calibration=False), design))


def per_design() -> None:
    from leaffab.sweep.evaluate import evaluate_design

    design, inputs = _inputs()
    cases = [("prototype (n 5, L1 70, L2 30)", design)]
    for n in (4, 6, 8):
        cases.append((f"n {n}", replace(design, pattern=replace(design.pattern, n_cell=n))))
    cases.append(("L1 100, L2 45", replace(design, pattern=replace(design.pattern, L1_mm=100.0, L2_mm=45.0,
                                                                     outer_length_mm=100.0))))
    evaluate_design(design, inputs)  # imports and caches warmed
    for label, d in cases:
        best = (float("inf"), float("inf"))
        for _ in range(3):
            w0, c0 = time.perf_counter(), time.process_time()
            evaluate_design(d, inputs)
            best = min(best, (time.process_time() - c0, time.perf_counter() - w0))
        print(f"one design, {label}: {best[0]:.2f} s CPU ({best[1]:.2f} s wall)  [target < 3 s CPU]")


def throughput(rows: int = 16) -> None:
    """Designs per second with 1 and 2 workers (wall), and the CPU each design took in each case:
    on a shared machine the wall ratio says how many cores were free, the CPU ratio what the pool
    costs; on two idle cores the wall ratio is about 2 x (CPU per design, 1 worker) / (CPU per
    design, 2 workers)."""
    from leaffab.design.loader import parse_toml
    from leaffab.inputfiles import read_input
    from leaffab.resources import template_path
    from leaffab.sweep.engine import Engine
    from leaffab.sweep.evaluate import Task, row_id

    _, inputs = _inputs()
    path = template_path("paper-prototype")
    data = parse_toml(read_input(path, what="design"), where=str(path))
    gaps = [round(4.0 + 0.5 * i, 1) for i in range(rows + 2)]
    tasks = [Task(i, row_id(data, {"pet.gap_mm": g}, inputs), data, str(path), (("pet.gap_mm", g),), inputs)
             for i, g in enumerate(gaps)]
    def lifetime(workers: int, batch: list) -> tuple[float, float]:
        """(wall of the batch after the warm-up, CPU of this process and its workers over the
        engine's whole life, their start included)."""
        t0, c0 = os.times(), time.process_time()
        engine = Engine(workers=workers)
        engine.run(tasks[:workers], lambda r: None)  # the workers start and import leaffab
        w0 = time.perf_counter()
        engine.run(batch, lambda r: None)
        wall = time.perf_counter() - w0
        engine.close()  # the workers exit and are reaped: their CPU time is counted now
        t1 = os.times()
        cpu = (time.process_time() - c0) + (t1.children_user - t0.children_user) + (t1.children_system - t0.children_system)
        return wall, cpu

    rates, cpus = {}, {}
    for workers in (1, 2):
        wall, cpu = lifetime(workers, tasks[2:])
        _, start = lifetime(workers, [])  # the same engine with the warm-up only: its start and two designs
        rates[workers] = rows / wall
        cpus[workers] = (cpu - start) / rows
        print(f"{workers} worker{'s' if workers > 1 else ''}: {rows} designs in {wall:.1f} s wall = "
              f"{rates[workers]:.2f} designs/s, {cpus[workers]:.2f} s CPU per design (this process and the "
              f"workers, their start excluded; load average {os.getloadavg()[0]:.1f})")
    print(f"2 workers / 1 worker throughput: {rates[2] / rates[1]:.2f}x measured (wall, as the machine is); "
          f"{2 * cpus[1] / cpus[2]:.2f}x on two idle cores (2 x the CPU-per-design ratio)  [target >= 1.7x]")


def design_for() -> None:
    with tempfile.TemporaryDirectory() as d:
        cmd = [sys.executable, "-m", "leaffab.cli", "design-for", "--object-mass", "50", "--object-radius", "40",
               "--drop-height", "500", "-o", str(Path(d) / "out"), "--workers", "2", "--json"]
        before = os.times()
        w0 = time.perf_counter()
        r = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - w0
        after = os.times()
        if r.returncode != 0:
            print(r.stderr)
            return
        doc = json.loads(r.stdout)
        cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
        best = doc["designs"][0] if doc["designs"] else None
        print(f"design-for 50 g, r 40 mm, 500 mm, defaults, 2 workers: {wall:.0f} s wall, {cpu:.0f} s CPU (all "
              f"processes), {doc['evaluated']} designs evaluated, {doc['banded']} banded  [target < 600 s wall on 2 "
              f"cores]; load average {os.getloadavg()[0]:.1f}")
        if best:
            top = "none found" if best["h_escape_m"] is None else f"{best['h_escape_m'] * 1000:.0f} mm"
            print(f"  best: {best['values']}, window {best['h_trigger_m'] * 1000:.0f} mm to {top}, "
                  f"margin {best['margin']:.2f}")


if __name__ == "__main__":
    per_design()
    throughput()
    if "--skip-design-for" not in sys.argv:
        design_for()
