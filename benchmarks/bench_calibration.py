"""Time the calibration of a 100-cycle, 200,000-row test export (target: under 2 s).

Plain Python; prints numbers. Run: ``python benchmarks/bench_calibration.py``.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _generator():
    spec = importlib.util.spec_from_file_location("generate_example", ROOT / "calibration" / "generate_example.py")
    mod = sys.modules.setdefault("generate_example", importlib.util.module_from_spec(spec))
    spec.loader.exec_module(mod)
    return mod


def main() -> None:
    gen = _generator()
    truth = gen.Truth(n_cycles=100, points_per_cycle=2000)
    with tempfile.TemporaryDirectory() as tmp:
        path = gen.write_instron(Path(tmp) / "big.csv", truth)
        rows = sum(1 for _ in path.open()) - 9
        print(f"file: {rows} data rows, {truth.n_cycles} cycles, {path.stat().st_size / 1e6:.1f} MB")

        t0 = time.perf_counter()
        from leaffab.calibration import calibrate_file

        t1 = time.perf_counter()
        best = float("inf")
        for _ in range(3):
            s = time.perf_counter()
            r = calibrate_file(path, width_mm=truth.width_mm, flap_length_mm=truth.flap_length_mm,
                               initial_angle_deg=truth.initial_angle_deg)
            best = min(best, time.perf_counter() - s)
        print(f"import leaffab.calibration: {t1 - t0:.3f} s")
        print(f"calibrate_file (best of 3): {best:.3f} s  -> kappa_per_width {r.kappa_per_width:.4f}, "
              f"rest {r.rest_angle_deg:.2f} deg, {r.cycles_found} cycles")

        exe = Path(sys.executable).with_name("leaffab")
        args = [str(exe)] if exe.exists() else [sys.executable, "-m", "leaffab"]
        s = time.perf_counter()
        subprocess.run(args + ["calibrate", str(path), "--width", "25", "--flap-length", "20",
                               "--initial-angle", "100", "-o", str(Path(tmp) / "CAL.json")], check=True,
                       stdout=subprocess.DEVNULL)
        print(f"leaffab calibrate (whole process, incl. interpreter start): {time.perf_counter() - s:.3f} s")
        s = time.perf_counter()
        subprocess.run(args + ["calibrate", str(path), "--width", "25", "--flap-length", "20",
                               "--initial-angle", "100", "--plot", str(Path(tmp) / "cal.png")], check=True,
                       stdout=subprocess.DEVNULL)
        print(f"leaffab calibrate --plot cal.png (whole process): {time.perf_counter() - s:.3f} s")


if __name__ == "__main__":
    main()
