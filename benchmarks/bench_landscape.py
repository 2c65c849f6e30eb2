"""Timings (plain Python; run with the project's interpreter, prints numbers).

Targets on the 2-core reference machine: a 4001-point landscape < 20 ms in-process, the 181 x 181
xi map < 1 s in-process, ``leaffab landscape --json`` wall time within 2x of
``python -c "import numpy, scipy"``.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from leaffab.design import load_design
from leaffab.asbuilt import landscape, xi_map
from leaffab.resources import template_path


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


def wall(argv, repeat: int = 7) -> tuple[float, float]:
    return best_of(lambda: subprocess.run(argv, check=True, stdout=subprocess.DEVNULL), repeat)


def main() -> None:
    theory = load_design(template_path("theory-identical-kappa"))
    prototype = load_design(template_path("paper-prototype"))
    landscape(theory, points=4001)  # warm caches
    for name, d in (("theory-identical-kappa", theory), ("paper-prototype", prototype)):
        b, m = best_of(lambda: landscape(d, points=4001), 30)
        print(f"landscape 4001 points ({name}): best {b * 1e3:.2f} ms, median {m * 1e3:.2f} ms  (target < 20 ms)")
    b, m = best_of(lambda: xi_map(theory), 5)
    print(f"xi map 181 x 181 (theory-identical-kappa): best {b:.3f} s, median {m:.3f} s  (target < 1 s)")

    exe = Path(sys.executable)
    leaffab = exe.with_name("leaffab")
    cmd = [str(leaffab)] if leaffab.exists() else [sys.executable, "-m", "leaffab"]
    ref_b, ref_m = wall([sys.executable, "-c", "import numpy, scipy"])
    cli_b, cli_m = wall(cmd + ["landscape", str(template_path("theory-identical-kappa")), "--json"])
    print(f'python -c "import numpy, scipy": best {ref_b * 1e3:.0f} ms, median {ref_m * 1e3:.0f} ms')
    print(f"leaffab landscape --json:       best {cli_b * 1e3:.0f} ms, median {cli_m * 1e3:.0f} ms "
          f"(ratio of medians {cli_m / ref_m:.2f}, target <= 2)")
    print(f"cpus: {os.cpu_count()}")


if __name__ == "__main__":
    main()
