"""Units of test-machine columns: see :mod:`leaffab.readers.units` (kept here for existing imports)."""

from leaffab.readers.units import (DEFAULT_UNIT, DISPLAY, FACTORS, LBF_N, UNIT_NAMES, factor, is_unit,  # noqa: F401
                                   normalise_unit)
