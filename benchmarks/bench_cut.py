"""Wall time of ``leaffab cut`` on the paper prototype against the bare import of its libraries.

Target: within 4x of ``python -c "import numpy, scipy, shapely, ezdxf"``.
Run: ``python benchmarks/bench_cut.py [repeats]``; prints medians in seconds and the ratio, of wall
time and of CPU time (user + system of the child process: the comparable number on a shared machine).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _time(cmd: list[str], repeats: int) -> tuple[float, float]:
    import resource

    walls, cpus = [], []
    for _ in range(repeats):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        walls.append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append((r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime))
    return statistics.median(walls), statistics.median(cpus)


def main(repeats: int = 5) -> None:
    from leaffab.resources import template_path

    design = str(template_path("paper-prototype"))
    with tempfile.TemporaryDirectory() as tmp:
        cut = _time([sys.executable, "-m", "leaffab", "cut", design, "-o", str(Path(tmp) / "out")], repeats)
    base = _time([sys.executable, "-c", "import numpy, scipy, shapely, ezdxf"], repeats)
    print(f"import numpy, scipy, shapely, ezdxf: wall {base[0]:.3f} s, CPU {base[1]:.3f} s (median of {repeats})")
    print(f"leaffab cut paper-prototype:         wall {cut[0]:.3f} s, CPU {cut[1]:.3f} s (median of {repeats})")
    print(f"ratio: wall {cut[0] / base[0]:.2f}x, CPU {cut[1] / base[1]:.2f}x (target <= 4x)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
