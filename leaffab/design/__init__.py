"""Design files: the schema (one declaration for loader, CLI and docs) and the TOML loader."""

from leaffab.design.model import (
    BallSpec,
    CalibrationSpec,
    CombSpec,
    CreaseSpec,
    Design,
    DynamicsSpec,
    FabricationSpec,
    LayerSpec,
    PatternSpec,
    PetSpec,
)
from leaffab.design.loader import design_from_dict, dump_design, load_design

__all__ = [
    "BallSpec",
    "CalibrationSpec",
    "CombSpec",
    "CreaseSpec",
    "Design",
    "DynamicsSpec",
    "FabricationSpec",
    "LayerSpec",
    "PatternSpec",
    "PetSpec",
    "design_from_dict",
    "dump_design",
    "load_design",
]
