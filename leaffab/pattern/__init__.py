"""The flat leaf-out crease pattern (DESIGN-NOTES section 2) and its FOLD, SVG and ORIPA .cp exports."""

from leaffab.pattern.geometry import CreasePattern, leaf_out_pattern, pattern_for

__all__ = ["CreasePattern", "leaf_out_pattern", "pattern_for"]
