"""Regenerate the README's pictures from leaffab's own output: ``python docs/make_images.py``.

Every picture is made by a leaffab command on the bundled templates (the layer pictures by
``docs/render_layers.py``).
"""

import tempfile
from pathlib import Path

from leaffab.cli import main as leaffab
from leaffab.resources import bundled_dir, template_path

IMG = Path(__file__).parent / "img"


def run(*args) -> None:
    code = leaffab([str(a) for a in args])
    if code != 0:
        raise SystemExit(f"leaffab {' '.join(map(str, args))} failed ({code})")


def main() -> None:
    from leaffab.design import load_design
    from leaffab.pattern import pattern_for
    from leaffab.pattern.plot import plot_crease_pattern

    IMG.mkdir(exist_ok=True)
    proto, theory = template_path("paper-prototype"), template_path("theory-identical-kappa")
    plot_crease_pattern(pattern_for(load_design(proto)), IMG / "crease-pattern.png",
                        title="paper prototype: n = 5, L1 = 70 mm, L2 = 30 mm")
    run("landscape", theory, "--plot", IMG / "landscape-theory.png")
    run("landscape", proto, "--plot", IMG / "landscape-prototype.png")
    run("xi-map", theory, "--step", "2", "--plot", IMG / "xi-map.png")
    run("simulate", theory, "--control", "1,2", "--compare", "1,2,3",
        "--plot", IMG / "simulate-pinch.png")
    run("shape", proto, "--state", "closed", "-o", IMG / "shape-closed.png")
    with tempfile.TemporaryDirectory() as tmp:
        run("calibrate", bundled_dir("calibration") / "pet-crease-cyclic-100.csv", "--width", "25",
            "--flap-length", "20", "--initial-angle", "100", "-o", Path(tmp) / "cal.json",
            "--plot", IMG / "calibration.png")


if __name__ == "__main__":
    main()
