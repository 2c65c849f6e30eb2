"""Timings of the min-path search (docs/model.md §4a; plain Python, prints numbers).

Target: the search adds < 1 s to ``leaffab landscape`` and ``leaffab predict`` for n <= 8. Printed:
CPU and wall time of the search itself for n = 3..8 on boundary-only PET (the prototype's family)
and identical-kappa (the theory design's) designs, both as ``predict`` runs it (the uniform start
first, the others only when it does not settle a half) and as ``landscape`` runs it (every start,
with the stability check), and ``predict`` with and without the search on the prototype. CPU time
is the comparable number on a shared machine.
"""

from __future__ import annotations

import os
import time

from leaffab.asbuilt import landscape, solve
from leaffab.design import design_from_dict, load_design
from leaffab.paths.search import min_energy_path
from leaffab.resources import template_path


def boundary_pet(n):
    return design_from_dict({
        "pattern": {"n_cell": n, "L1_mm": 70.0, "L2_mm": 30.0},
        "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 0.0}, "sub": {"kappa": 0.0},
                    "boundary": {"kappa_per_width": 0.76, "rest_angle_deg": -71.8}},
        "pet": {"creases": ["boundary"], "cut_length_mm": 1.0, "gap_mm": 11.5, "clearance_mm": 0.5},
    })


def identical_kappa(n):
    return design_from_dict({
        "pattern": {"n_cell": n, "L1_mm": 70.0, "L2_mm": 30.0},
        "creases": {"main": {"kappa": 1.0, "rest_angle_deg": 120.0}, "sub": {"kappa": 1.0},
                    "boundary": {"kappa": 1.0, "rest_angle_deg": -30.0}},
        "pet": {"creases": []},
    })


def timed(fn, repeat):
    """(best CPU s, best wall s) over ``repeat`` runs."""
    cpu, wall = [], []
    for _ in range(repeat):
        c, w = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    return min(cpu), min(wall)


def main() -> None:
    for name, make in (("boundary-only PET", boundary_pet), ("identical kappa", identical_kappa)):
        for n in range(3, 9):
            d = make(n)
            ab = solve(d)  # the laminate as cut, solved once: the search gets its springs
            ls = landscape(d, as_built=ab)
            c1, w1 = timed(lambda: min_energy_path(d, ls, springs=ab.springs, stability=False), 5)
            c2, w2 = timed(lambda: min_energy_path(d, ls, springs=ab.springs, all_starts=True), 3)
            print(f"{name:18s} n = {n}: as predict runs it cpu {c1 * 1e3:6.1f} ms (wall {w1 * 1e3:6.1f}); "
                  f"every start + stability cpu {c2 * 1e3:6.1f} ms (wall {w2 * 1e3:6.1f})  (target < 1000 ms)")
    from leaffab.prediction import threshold

    proto = load_design(template_path("paper-prototype"))
    threshold.predict(proto)
    c, w = timed(lambda: threshold.predict(proto), 10)
    real = threshold.trigger_barrier

    def uniform_only(design, ls, **_):
        return float(ls.delta_E_g_J), "uniform", None

    threshold.trigger_barrier = uniform_only
    try:
        c0, w0 = timed(lambda: threshold.predict(proto), 10)
    finally:
        threshold.trigger_barrier = real
    print(f"predict(paper-prototype): cpu {c * 1e3:.1f} ms with the search, {c0 * 1e3:.1f} ms without "
          f"(wall {w * 1e3:.1f} / {w0 * 1e3:.1f} ms)")
    print(f"cpus: {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
