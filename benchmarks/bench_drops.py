"""Time learning from drops (targets: ``leaffab drops fit`` of one input to 30 drops under 30 s on 2
cores; ``leaffab drops next`` under 10 s), each as a whole process on the prototype with its bundled
calibration and 30 SYNTHETIC drops made from the model at a known loss factor (0.15).

Run: python benchmarks/bench_drops.py
Prints wall time, CPU time (the process and every worker it started) and the machine's load: the
machine may be shared, so CPU time is the one to compare.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from _drops import around_both_ends, around_trigger, synthetic_outcomes, write_drops  # noqa: E402

from leaffab.design import load_design  # noqa: E402
from leaffab.resources import template_path  # noqa: E402


def timed(args):
    t0, c0 = time.perf_counter(), os.times()
    subprocess.run([sys.executable, "-m", "leaffab", *args], check=True, stdout=subprocess.DEVNULL)
    c1 = os.times()
    cpu = (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system)
    return time.perf_counter() - t0, cpu


if __name__ == "__main__":
    from leaffab.dynamics.model import drop_model
    from leaffab.dynamics.window import capture_window
    from leaffab.prediction.calibrated import design_calibration, from_cal_json

    proto = template_path("paper-prototype")
    design = load_design(proto)
    result = design_calibration(design)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    w = capture_window(drop_model(design, cal, loss_factor=0.15))
    t = w.h_trigger_m * 1000
    e = math.inf if w.h_escape_m is None else w.h_escape_m * 1000
    folder = Path(tempfile.mkdtemp(prefix="leaffab-bench-drops-"))
    heights = around_trigger(t, seed=0) if math.isinf(e) else around_both_ends(t, e, seed=0)
    drops = write_drops(folder / "drops.csv", heights, synthetic_outcomes(heights, t, e, 15.0, seed=0))
    fit = folder / "fit.json"
    print(f"machine: {os.cpu_count()} cores, load average {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    cases = [
        ("drops fit, input chosen by the fit (30 drops)", ["drops", "fit", str(proto), str(drops), "-o", str(fit)], 30),
        ("drops fit --param dynamics.loss_factor", ["drops", "fit", str(proto), str(drops), "--param",
                                                    "dynamics.loss_factor", "-o", str(folder / "fit2.json")], 30),
        ("drops fit --param ... --jobs 1", ["drops", "fit", str(proto), str(drops), "--param", "dynamics.loss_factor",
                                            "--jobs", "1", "-o", str(folder / "fit3.json")], 30),
        ("drops next (no fit: chooses, tabulates)", ["drops", "next", str(proto), str(drops)], 10),
        ("drops next --drops-fit FIT.json", ["drops", "next", str(proto), str(drops), "--drops-fit", str(fit)], 10),
    ]
    for label, args, target in cases:
        wall, cpu = timed(args)
        print(f"{label:<46} {wall:6.1f} s wall, {cpu:6.1f} s CPU (target < {target} s)")
