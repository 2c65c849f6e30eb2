"""Units of test-machine columns: see :mod:`leaffab.readers.units` (kept here for existing imports)."""

from leaffab.readers.units import (DEFAULT_UNIT, DISPLAY, KGF_N, LBF_N, factor, is_unit,  # noqa: F401
                                   normalise_unit, parse)
