"""Rigid-origami kinematics of the leaf-out pattern (DESIGN-NOTES sections 3 and 4)."""
