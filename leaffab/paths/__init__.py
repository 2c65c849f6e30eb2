"""The lowest barrier between the open and closed states over the whole rigid-origami configuration
space at O, not only along the uniform path (docs/model.md §4 and §4a).

Sits between kinematics/energy and prediction: it imports :mod:`leaffab.kinematics` and
:mod:`leaffab.energy`, and :mod:`leaffab.prediction` and the commands import it.
"""
