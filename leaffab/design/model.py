"""Frozen, typed design objects returned by the loader. Lengths in mm, angles in degrees (as in
the file); each object offers radians where physics code needs them."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class PatternSpec:
    """``[pattern]``: the leaf-out geometry (docs/model.md §2)."""

    n_cell: int
    L1_mm: float
    L2_mm: float
    outer_length_mm: float

    @property
    def alpha_rad(self) -> float:
        """Central angle alpha = pi / n_cell."""
        return math.pi / self.n_cell


@dataclass(frozen=True)
class CreaseSpec:
    """``[creases.X]``: exactly one of ``kappa`` (N mm/rad) and ``kappa_per_width``
    (N mm/rad per mm of effective width) is set; ``rest_angle_deg`` is None only for ``sub``,
    meaning "from the Miura vertex at the main rest angle" (docs/model.md §5)."""

    kappa: float | None
    kappa_per_width: float | None
    rest_angle_deg: float | None

    @property
    def rest_angle_rad(self) -> float | None:
        return None if self.rest_angle_deg is None else math.radians(self.rest_angle_deg)


@dataclass(frozen=True)
class PetSpec:
    """``[pet]``: perforated PET strips (docs/model.md §6)."""

    creases: tuple[str, ...]
    cut_length_mm: float
    gap_mm: float
    clearance_mm: float
    strip_width_mm: float
    bond_peel_N_per_mm: float = 0.5


@dataclass(frozen=True)
class BallSpec:
    """``[ball]``: the dropped object."""

    mass_g: float
    radius_mm: float
    restitution: float = 0.5
    restitution_speed_m_s: float = 2.5
    modulus_MPa: float = 0.482
    poisson_ratio: float = 0.33

    @property
    def mass_kg(self) -> float:
        return self.mass_g / 1000.0


@dataclass(frozen=True)
class CombSpec:
    """``[fabrication.comb]``: tooth sizes of the paper comb creases."""

    tooth_pitch_mm: float
    tooth_depth_mm: float
    side_clearance_mm: float


@dataclass(frozen=True)
class FabricationSpec:
    """``[fabrication]``: laser cutting settings."""

    kerf_mm: float
    sheet_mm: tuple[float, float]
    fold_margin_deg: float
    comb: CombSpec
    adhesive_inset_mm: float = 0.5
    pin_diameter_mm: float = 3.0
    pin_clearance_mm: float = 0.1
    pin_height_mm: float = 3.0
    head_clearance_mm: float = 5.0


@dataclass(frozen=True)
class LayerSpec:
    """One ``[[layers]]`` entry; the stack is bottom to top."""

    name: str
    material: str
    thickness_mm: float
    role: str
    density_kg_m3: float | None = None


@dataclass(frozen=True)
class LaserSetting:
    """One ``[[laser]]`` entry: speed, power and passes for cutting ``material`` (``*``: any) to the
    depth ``kind`` (through, kiss, liner, engrave)."""

    material: str
    kind: str
    speed_mm_s: float
    power_pct: float
    passes: int = 1


@dataclass(frozen=True)
class DynamicsSpec:
    """``[dynamics]``: losses and the plate of the drop simulation (docs/model.md §9); a loss factor
    of None means "from the calibration, else the guess"."""

    loss_factor: float | None = None
    plate_friction: float = 0.3
    plate_restitution: float = 0.3
    plate_restitution_speed_m_s: float = 1.0
    drops_fit: Path | None = None
    """FIT.json whose fitted values the commands use (docs/model.md §10); resolved against the design file's folder."""


@dataclass(frozen=True)
class CalibrationSpec:
    """``[calibration]``: cyclic single-crease test data; ``data`` is resolved against the design
    file's folder."""

    data: Path
    width_mm: float
    flap_length_mm: float | None = None
    initial_angle_deg: float | None = None
    displacement_col: str | None = None
    force_col: str | None = None
    cycle_col: str | None = None
    angle_col: str | None = None
    moment_col: str | None = None


@dataclass(frozen=True)
class Design:
    """A validated design. ``source`` is the file it came from (None for an in-memory design).

    ``creases`` holds the sections ``main``, ``sub`` and ``boundary``; a calibration applied to one
    main role only adds an entry under that role's name (``main_inner`` / ``main_outer``), which
    the springs read before the section (docs/model.md §5)."""

    name: str
    description: str
    pattern: PatternSpec
    creases: dict[str, CreaseSpec] = field(hash=False)
    pet: PetSpec
    ball: BallSpec
    fabrication: FabricationSpec
    layers: tuple[LayerSpec, ...]
    calibration: CalibrationSpec | None = None
    source: Path | None = None
    dynamics: DynamicsSpec = DynamicsSpec()
    laser: tuple[LaserSetting, ...] = ()
    """The ``[[laser]]`` entries the design gives (the defaults fill in the rest:
    :meth:`Design.laser_setting`)."""

    def laser_setting(self, material: str, kind: str) -> LaserSetting:
        """Speed, power and passes for cutting ``material`` to depth ``kind``: the design's own
        ``[[laser]]`` entry for them, else the default for that material, else the design's or the
        default ``*`` entry (docs/model.md §8)."""
        from leaffab.design.schema import SECTIONS_BY_NAME

        defaults = tuple(LaserSetting(**d) for d in SECTIONS_BY_NAME["laser"].defaults)
        for pool in ((self.laser, material), (defaults, material), (self.laser, "*"), (defaults, "*")):
            for entry in pool[0]:
                if entry.material == pool[1] and entry.kind == kind:
                    return entry
        raise KeyError(kind)

    @property
    def main(self) -> CreaseSpec:
        return self.creases["main"]

    @property
    def sub(self) -> CreaseSpec:
        return self.creases["sub"]

    @property
    def boundary(self) -> CreaseSpec:
        return self.creases["boundary"]
