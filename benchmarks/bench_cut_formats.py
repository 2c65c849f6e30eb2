"""Time of each cut-file writer on the paper prototype's six layer drawings.

Run: ``python benchmarks/bench_cut_formats.py [repeats]``; prints the median seconds per format for
all six layers and the total size written.
"""

from __future__ import annotations

import statistics
import sys
import time


def main(repeats: int = 3) -> None:
    from leaffab.design import load_design
    from leaffab.asbuilt import fabricate
    from leaffab.fabrication.cutset import layer_label
    from leaffab.fabrication.layout import layer_drawing
    from leaffab.resources import template_path
    from leaffab.writers import get_writer

    design = load_design(template_path("paper-prototype"))
    fab = fabricate(design)
    drawings = [layer_drawing(fab, lc, label=layer_label(design, lc.layer, fab.kerf_mm)) for lc in fab.compensated]
    for fmt, version in (("dxf", "R2010"), ("dxf", "R12"), ("svg", "R2010"), ("pdf", "R2010"), ("lbrn2", "R2010")):
        writer = get_writer(fmt, dxf_version=version)
        writer(drawings[0])  # imports and font loading outside the timing
        times, size = [], 0
        for _ in range(repeats):
            t0 = time.perf_counter()
            size = sum(len(writer(d)) for d in drawings)
            times.append(time.perf_counter() - t0)
        name = f"{fmt} {version}" if fmt == "dxf" else fmt
        print(f"{name:10s} {statistics.median(times):7.3f} s for {len(drawings)} layers, {size / 1e6:6.2f} MB")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
