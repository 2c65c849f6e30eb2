"""Regenerate the README's pictures from leaffab's own output: ``python docs/make_images.py``."""

from pathlib import Path

from leaffab.design import load_design
from leaffab.pattern import pattern_for
from leaffab.pattern.plot import plot_crease_pattern
from leaffab.resources import template_path

IMG = Path(__file__).parent / "img"


def main() -> None:
    IMG.mkdir(exist_ok=True)
    design = load_design(template_path("paper-prototype"))
    plot_crease_pattern(pattern_for(design), IMG / "crease-pattern.png",
                        title="paper prototype: n = 5, L1 = 70 mm, L2 = 30 mm")


if __name__ == "__main__":
    main()
