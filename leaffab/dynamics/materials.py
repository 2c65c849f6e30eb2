"""Layer densities and the leaf's mass distribution (docs/model.md §9: "each layer's thickness
times its density").

Defaults by material name, used when a ``[[layers]]`` entry gives no ``density_kg_m3``:

- PET film 1380 kg/m^3: biaxially oriented PET (DuPont Teijin Films, Mylar A datasheet: 1.39 g/cm^3).
- nylon film 1140 kg/m^3: polyamide 6/6 (1.14 g/cm^3, standard handbook value).
- paper / card / Bristol 780 kg/m^3: the paper's card, Strathmore 500 Series 3-ply Bristol, is sold
  at 390 g/m^2 for 0.5 mm (range 700-860 kg/m^3, leaffab.dynamics.defaults).
- adhesive / tape 1000 kg/m^3: a GUESS for an acrylic pressure-sensitive adhesive film (0.9-1.2 g/cm^3).

The stiffener layer lies only in strips along its creases, so it is a line mass on each crease
(thickness x density x strip width, per metre of crease), and so does the adhesive directly under it
(the PET's own bond, docs/model.md §8; counted over the whole strip width, an upper bound, since
it is cut away from the strip's crease band); every other layer covers the panels.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from leaffab.errors import LeaffabError

DEFAULT_DENSITIES_KG_M3 = (
    (r"\bpet\b|polyester|mylar", 1380.0, "PET, Mylar A datasheet 1.39 g/cm^3"),
    (r"nylon|polyamide", 1140.0, "nylon 6/6, 1.14 g/cm^3"),
    (r"paper|card|bristol", 780.0, "Strathmore 500 Bristol 3-ply: 390 g/m^2 at 0.5 mm"),
    (r"adhesive|tape|vhb|tack", 1000.0, "GUESS: acrylic adhesive film"),
)
"""(pattern on the lower-case material name, density, source) in the order they are tried."""


def layer_density_kg_m3(layer, *, where: str = "design") -> float:
    """The layer's ``density_kg_m3``, or the default for its material name."""
    if layer.density_kg_m3 is not None:
        return float(layer.density_kg_m3)
    name = layer.material.lower()
    for pattern, rho, _ in DEFAULT_DENSITIES_KG_M3:
        if re.search(pattern, name):
            return rho
    raise LeaffabError(f"{where}: [[layers]] {layer.name!r}: no default density for material {layer.material!r}; "
                       "give density_kg_m3")


@dataclass(frozen=True)
class MassModel:
    """Areal density of the panels (kg/m^2) and line density of the stiffener strips (kg/m)."""

    panel_kg_m2: float
    stiffener_kg_m: float
    stiffener_roles: tuple[str, ...]

    def scaled(self, factor: float) -> MassModel:
        return MassModel(self.panel_kg_m2 * factor, self.stiffener_kg_m * factor, self.stiffener_roles)


def layer_kind(layer) -> str | None:
    """``paper`` or ``adhesive`` when the layer takes that default density (for the band's
    one-at-a-time density changes), else None."""
    if layer.density_kg_m3 is not None:
        return None
    name = layer.material.lower()
    for kind, (pattern, _, _) in zip(("pet", "nylon", "paper", "adhesive"), DEFAULT_DENSITIES_KG_M3):
        if re.search(pattern, name):
            return kind if kind in ("paper", "adhesive") else None
    return None


def mass_model(design, *, density_scale: float = 1.0, kind_scale: dict | None = None) -> MassModel:
    """The leaf's mass distribution from its ``[[layers]]`` (thickness x density per layer);
    ``kind_scale`` scales the default density of one kind of layer (``paper``, ``adhesive``)."""
    where = str(design.source or design.name)
    panel = 0.0
    line = 0.0
    layers = list(design.layers)
    for k, layer in enumerate(layers):
        rho = layer_density_kg_m3(layer, where=where) * density_scale * (kind_scale or {}).get(layer_kind(layer), 1.0)
        bonds_pet = layer.role == "adhesive" and k + 1 < len(layers) and layers[k + 1].role == "stiffener"
        if layer.role == "stiffener" or bonds_pet:
            line += layer.thickness_mm / 1000.0 * rho * design.pet.strip_width_mm / 1000.0
        else:
            panel += layer.thickness_mm / 1000.0 * rho
    return MassModel(panel, line, tuple(design.pet.creases))
