"""How much of the design space ``leaffab cut`` makes (at least 90 %).

Grid n = 4..12 x L1 in {40, 70, 110, 150} mm x L2/L1 in {0.25, 0.43, 0.55, 0.7}, the prototype's
stack and fabrication settings. Prints the rate on a sheet large enough (the target), how many of
those cut on the prototype's own bed (610 x 457 mm, as drawn or turned by 90 deg) and how many only
on a larger one, the refusal reasons and the time per design.
Run: ``python benchmarks/bench_design_space.py``.
"""

from __future__ import annotations

import collections
import time


def main() -> None:
    from dataclasses import replace

    from leaffab.design import load_design
    from leaffab.asbuilt.design_space import cut_map, larger_bed_rate, success_rate
    from leaffab.resources import template_path

    base = load_design(template_path("paper-prototype"))
    t0 = time.perf_counter()
    points = []
    for n in range(4, 13):
        d = replace(base, pattern=replace(base.pattern, n_cell=n))
        got = cut_map(d, L1_mm=[40.0, 70.0, 110.0, 150.0], ratios=[0.25, 0.43, 0.55, 0.7])
        for p in got:
            if not p.cuts and not p.cuts_on_larger_bed:
                print(f"n={n} L1={p.L1_mm:g} L2={p.L2_mm:g}: {p.message}")
        points += got
    dt = time.perf_counter() - t0
    big = sum(p.cuts or p.cuts_on_larger_bed for p in points)
    print(f"cut on a sheet large enough: {big} of {len(points)} designs = {100 * big / len(points):.1f} %")
    print(f"  of them on the bed {base.fabrication.sheet_mm}: {sum(p.cuts for p in points)} "
          f"({100 * success_rate(points):.1f} %), only on a larger bed: {sum(p.cuts_on_larger_bed for p in points)} "
          f"({100 * larger_bed_rate(points):.1f} %)")
    for reason, k in collections.Counter(p.reason for p in points if not p.cuts and not p.cuts_on_larger_bed).most_common():
        print(f"  refused ({reason}): {k}")
    print(f"{dt:.1f} s, {dt / len(points):.2f} s per design")


if __name__ == "__main__":
    main()
