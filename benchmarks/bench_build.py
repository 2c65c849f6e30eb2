"""Timings: the report's design-space map of the paper prototype (target < 1 s), ``leaffab build``
with the bundled defaults (target < 6 s with the capture window, < 3 s without it; the report's map
at its default 5 x 5 grid; "without the window" is the build less the window's in-process time),
and the in-process cost of solve, predict and tune on the paper prototype.

Run: ``python benchmarks/bench_build.py [repeats]``; prints medians in seconds, wall and CPU time
(on a shared machine the CPU time is the comparable one).
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _median(fn, repeats: int) -> tuple[float, float]:
    """(median wall s, median CPU s of this process) of ``fn``."""
    walls, cpus = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus)


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _build(tmp: str) -> None:
    env = {k: v for k, v in os.environ.items() if k != "LEAFFAB_DESIGN_SPACE_GRID"}  # the default grid
    subprocess.run([sys.executable, "-m", "leaffab", "build", "-o", str(Path(tmp) / "out")], check=True,
                   stdout=subprocess.DEVNULL, cwd=tmp, env=env)


def _window(design):
    """The capture window as build computes it (the bundled calibration, the laminate as cut), as
    a function to time: the calibration and the solve are made once, outside it."""
    from leaffab.asbuilt import solve
    from leaffab.dynamics.answer import inputs_from_design, report_window
    from leaffab.prediction.calibrated import design_calibration, from_cal_json

    result = design_calibration(design)
    values = from_cal_json(result.to_json_dict(), where=str(design.calibration.data))
    inputs = inputs_from_design(design, values, result, as_built=solve(design))
    return lambda: report_window(design, inputs)


def _map_by_whole_cuts(design, points: int) -> None:
    """The map's grid tried by :func:`leaffab.asbuilt.design_space.try_cut` (the cut as it writes
    files), for comparison with the map's trial cuts."""
    import numpy as np

    from leaffab.asbuilt.design_space import L1_RANGE_MM, RATIO_RANGE, try_cut, variant

    for r in np.linspace(*RATIO_RANGE, points):
        for L1 in np.linspace(*L1_RANGE_MM, points):
            try_cut(variant(design, float(L1), round(float(L1 * r), 3)), bed_mm=design.fabrication.sheet_mm)


def main(repeats: int = 3) -> None:
    from leaffab.asbuilt import solve
    from leaffab.asbuilt.design_space import GRID_POINTS, cut_map
    from leaffab.design import load_design
    from leaffab.prediction.threshold import predict
    from leaffab.prediction.tuning import tune
    from leaffab.resources import template_path

    design = load_design(template_path("paper-prototype"))
    cut_map(design, points=2)  # imports and first-use costs outside the timing
    t_map = _median(lambda: cut_map(design, points=GRID_POINTS), repeats)
    t_whole = _median(lambda: _map_by_whole_cuts(design, GRID_POINTS), 1)
    with tempfile.TemporaryDirectory() as tmp:
        walls, cpus = [], []
        for _ in range(repeats):
            c0, t0 = _child_cpu(), time.perf_counter()
            _build(tmp)
            walls.append(time.perf_counter() - t0)
            cpus.append(_child_cpu() - c0)
        build = statistics.median(walls), statistics.median(cpus)
    t_window = _median(_window(design), repeats)
    t_solve = _median(lambda: solve(design, cache=None), max(repeats, 5))
    t_predict = _median(lambda: predict(design), max(repeats, 5))  # its plan from the cache after the first
    t_tune = _median(lambda: tune(design, 0.3), repeats)
    print(f"report design-space map, {GRID_POINTS} x {GRID_POINTS} (in-process): wall {t_map[0]:.2f} s, "
          f"CPU {t_map[1]:.2f} s (median of {repeats}; target < 1 s)")
    print(f"  the same map by whole cuts (try_cut: fabricate and the shop plan, once): wall {t_whole[0]:.2f} s, "
          f"CPU {t_whole[1]:.2f} s")
    print(f"leaffab build (bundled defaults, a process):     wall {build[0]:.2f} s, CPU {build[1]:.2f} s "
          "(target < 6 s)")
    print(f"  its capture window (in-process): wall {t_window[0]:.2f} s, CPU {t_window[1]:.2f} s; the build without "
          f"it: wall {build[0] - t_window[0]:.2f} s, CPU {build[1] - t_window[1]:.2f} s (target < 3 s); without the "
          f"window and the map: CPU {build[1] - t_window[1] - t_map[1]:.2f} s")
    print(f"as-built solve of the paper prototype, no cache: {t_solve[0] * 1000:.1f} ms (CPU {t_solve[1] * 1000:.1f} ms)")
    print(f"predict paper prototype (in-process):            {t_predict[0] * 1000:.1f} ms (CPU {t_predict[1] * 1000:.1f} ms)")
    print(f"tune to 0.3 m (in-process):                      {t_tune[0] * 1000:.1f} ms (CPU {t_tune[1] * 1000:.1f} ms)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
