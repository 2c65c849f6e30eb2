"""How much of the design space ``leaffab cut`` makes (at least 90 %).

Grid n = 4..12 x L1 in {40, 70, 110, 150} mm x L2/L1 in {0.25, 0.43, 0.55, 0.7}, the prototype's
stack and fabrication settings on a sheet large enough. Prints the rate, the refusal reasons and
the time per design. Run: ``python benchmarks/bench_design_space.py``.
"""

from __future__ import annotations

import collections
import time


def main() -> None:
    from dataclasses import replace

    from leaffab.design import load_design
    from leaffab.asbuilt.design_space import cut_map, success_rate
    from leaffab.resources import template_path

    base = load_design(template_path("paper-prototype"))
    t0 = time.perf_counter()
    points = []
    for n in range(4, 13):
        d = replace(base, pattern=replace(base.pattern, n_cell=n))
        got = cut_map(d, L1_mm=[40.0, 70.0, 110.0, 150.0], ratios=[0.25, 0.43, 0.55, 0.7])
        for p in got:
            if not p.cuts:
                print(f"n={n} L1={p.L1_mm:g} L2={p.L2_mm:g}: {p.message}")
        points += got
    dt = time.perf_counter() - t0
    print(f"cut: {sum(p.cuts for p in points)} of {len(points)} designs = {100 * success_rate(points):.1f} %")
    for reason, k in collections.Counter(p.reason for p in points if not p.cuts).most_common():
        print(f"  refused ({reason}): {k}")
    print(f"{dt:.1f} s, {dt / len(points):.2f} s per design")


if __name__ == "__main__":
    main()
