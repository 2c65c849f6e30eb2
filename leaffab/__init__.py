"""leaffab: leaf-out origami grippers from design to laser-cut layers to a drop-trigger height.

The pipeline, one subpackage a stage: :mod:`leaffab.design` (schema, loading) ->
:mod:`leaffab.pattern` (flat crease pattern) -> :mod:`leaffab.kinematics` -> :mod:`leaffab.energy`
-> :mod:`leaffab.fabrication` (layers, kerf, writers) -> :mod:`leaffab.calibration` ->
:mod:`leaffab.prediction` -> :mod:`leaffab.report`. :mod:`leaffab.cli` is a thin shell over them.
"""

__version__ = "0.1.0"
