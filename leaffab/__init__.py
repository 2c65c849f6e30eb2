"""leaffab: leaf-out origami grippers from design to laser-cut layers to a drop-trigger height.

The pipeline, one subpackage a stage: :mod:`leaffab.design` (schema, loading) ->
:mod:`leaffab.pattern` (flat crease pattern) -> :mod:`leaffab.kinematics` -> :mod:`leaffab.energy`
and :mod:`leaffab.fabrication` (layers, kerf), which know nothing of each other ->
:mod:`leaffab.asbuilt` (the laminate as cut and its springs, docs/model.md §8) ->
:mod:`leaffab.calibration`, :mod:`leaffab.prediction`, :mod:`leaffab.dynamics` -> :mod:`leaffab.report`
and :mod:`leaffab.web` -> :mod:`leaffab.commands`. :mod:`leaffab.cli` is a thin shell over them; the
import-linter contract in pyproject.toml keeps every import pointing down.
"""

__version__ = "0.1.0"
