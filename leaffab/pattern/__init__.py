"""The flat leaf-out crease pattern (DESIGN-NOTES section 2) and its FOLD and SVG exports."""

from leaffab.pattern.geometry import CreasePattern, leaf_out_pattern, pattern_for

__all__ = ["CreasePattern", "leaf_out_pattern", "pattern_for"]
