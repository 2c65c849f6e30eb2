"""Exports of folded states: OBJ meshes, FOLD files with one frame per path step, and matplotlib
pictures (PNG of one state, animated GIF of a path, energy and configuration-space plots)."""
