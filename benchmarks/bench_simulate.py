"""Time the rigid-origami path solver in-process (target: a 400-step path in under 1 s).

Run: python benchmarks/bench_simulate.py
"""

from __future__ import annotations

import math
import time

from leaffab.kinematics import rigid


def bench(n_cell: int, cells, step_deg: float, max_steps: int, repeats: int = 3) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        path = rigid.simulate(n_cell, cells, step_rad=math.radians(step_deg), max_steps=max_steps)
        best = min(best, time.perf_counter() - t0)
    steps = len(path.control_rad) - 1
    print(f"n={n_cell} control={','.join(map(str, cells)):<10} steps={steps:4d}  best {best:.3f} s "
          f"({best / max(steps, 1) * 1e3:.2f} ms/step)  max residual {path.closure_residual.max():.1e}  "
          f"[{path.stop_reason}]")
    return best


if __name__ == "__main__":
    # 400 steps of 0.4 deg from 7.1 deg reach 167.1 deg, inside the 180 deg bound.
    bench(5, (1, 2), 0.4, 400)
    bench(5, (1, 2, 3), 0.4, 400)
    bench(5, (1, 2, 3, 4, 5), 0.4, 400)
    bench(8, (1, 4), 0.4, 400)
