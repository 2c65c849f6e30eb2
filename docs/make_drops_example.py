"""Write docs/examples/prototype-drops.csv: 24 SYNTHETIC drops of the paper prototype for the README's
`drops fit` example, made from the simulated window (docs/model.md §9) with the bundled calibration
and a crease loss factor of 0.15 instead of its calibrated 0.28, scattered by s = 15 mm (seeded).

Run: python docs/make_drops_example.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from _drops import synthetic_outcomes  # noqa: E402

from leaffab.design import load_design  # noqa: E402
from leaffab.dynamics.model import drop_model  # noqa: E402
from leaffab.dynamics.window import capture_window  # noqa: E402
from leaffab.prediction.calibrated import design_calibration, from_cal_json  # noqa: E402
from leaffab.resources import template_path  # noqa: E402

TRUE_LOSS_FACTOR = 0.15
HEIGHTS_MM = (300, 350, 380, 400, 410, 410, 420, 425, 430, 430, 435, 440, 440, 445, 450, 455, 460, 470,
              480, 500, 550, 600, 700, 800)
"""Where a lab might drop: a first pass from 0.3 to 0.8 m, closer steps where the outcome changed."""


def main() -> None:
    design = load_design(template_path("paper-prototype"))
    result = design_calibration(design)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    w = capture_window(drop_model(design, cal, loss_factor=TRUE_LOSS_FACTOR))
    t = w.h_trigger_m * 1000
    e = math.inf if w.h_escape_m is None else w.h_escape_m * 1000
    outcomes = synthetic_outcomes(HEIGHTS_MM, t, e, 15.0, seed=2031)
    words = {"no_trigger": "none", "grasp": "held", "trigger_no_hold": "escaped"}
    out = ROOT / "docs" / "examples" / "prototype-drops.csv"
    out.parent.mkdir(exist_ok=True)
    lines = [f"# SYNTHETIC drops of the paper prototype, made by docs/make_drops_example.py from the drop model with",
             f"# dynamics.loss_factor = {TRUE_LOSS_FACTOR} (h_trigger {t:.0f} mm, "
             + ("no escape below the search limit" if math.isinf(e) else f"h_escape {e:.0f} mm")
             + ") and a scatter of 15 mm",
             "height_mm,outcome"]
    lines += [f"{h},{words[o]}" for h, o in zip(HEIGHTS_MM, outcomes)]
    out.write_text("\n".join(lines) + "\n")
    print(out)


if __name__ == "__main__":
    main()
