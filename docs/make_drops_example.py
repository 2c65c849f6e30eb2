"""Write docs/examples/prototype-drops.csv: 24 SYNTHETIC drops of the paper prototype for the README's
`drops fit` example, made from the simulated window (docs/model.md §9) with the bundled calibration
and a crease loss factor of 0.45 instead of its calibrated 0.28, scattered by s = 15 mm (seeded).

Run: python docs/make_drops_example.py
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from _drops import synthetic_outcomes  # noqa: E402

from leaffab.design import load_design  # noqa: E402
from leaffab.dynamics.model import drop_model  # noqa: E402
from leaffab.dynamics.window import capture_window  # noqa: E402
from leaffab.prediction.calibrated import design_calibration, from_cal_json  # noqa: E402
from leaffab.resources import template_path  # noqa: E402

TRUE_LOSS_FACTOR = 0.45
HEIGHTS_MM = (500, 550, 580, 590, 600, 600, 610, 620, 630, 650, 700, 800,
              880, 900, 920, 930, 940, 940, 950, 960, 980, 1000, 1050, 1100)
"""Where a lab might drop: a first pass from 0.5 to 1.1 m, closer steps where the outcome changed."""


def main() -> None:
    design = load_design(template_path("paper-prototype"))
    result = design_calibration(design)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    w = capture_window(replace(drop_model(design, cal, loss_factor=result.loss.value), loss_factor=TRUE_LOSS_FACTOR))
    t, e = w.h_trigger_m * 1000, w.h_escape_m * 1000
    outcomes = synthetic_outcomes(HEIGHTS_MM, t, e, 15.0, seed=2030)
    words = {"no_trigger": "none", "grasp": "held", "trigger_no_hold": "escaped"}
    out = ROOT / "docs" / "examples" / "prototype-drops.csv"
    out.parent.mkdir(exist_ok=True)
    lines = [f"# SYNTHETIC drops of the paper prototype, made by docs/make_drops_example.py from the drop model with",
             f"# dynamics.loss_factor = {TRUE_LOSS_FACTOR} (window {t:.0f} to {e:.0f} mm) and a scatter of 15 mm",
             "height_mm,outcome"]
    lines += [f"{h},{words[o]}" for h, o in zip(HEIGHTS_MM, outcomes)]
    out.write_text("\n".join(lines) + "\n")
    print(out)


if __name__ == "__main__":
    main()
