"""Figures (matplotlib, imported inside the plotting functions only)."""
