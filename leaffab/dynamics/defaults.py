"""Every input of the drop model with its default, its source and its plausible range
(docs/model.md §9; the README's drop-model table is this list). None is tuned to a drop result.

The ball is the paper's: polyurethane foam, 22.3 g in 179.6 cm^3 (radius 35 mm), i.e. 124 kg/m^3.
Its Young's modulus follows Gibson and Ashby's scaling for open-cell foams (Cellular Solids, 2nd
ed., 1997, ch. 5): ``E_foam / E_s = C (rho_foam / rho_s)^2`` with C about 1; with a flexible
polyurethane solid of ``rho_s`` 1200 kg/m^3 and ``E_s`` 45 MPa (the book's values for flexible
PU; read from it, not re-measured) that is 45 MPa x (124/1200)^2 = 0.48 MPa. The range 0.15-1.5
MPa covers C from 0.3 to 3 (foams scatter that much about the scaling line in the book's data).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Input:
    """One drop-model input: default, unit, plausible range [low, high], source; ``guess`` when no
    source fixes the value."""

    name: str
    key: str
    value: float
    unit: str
    low: float
    high: float
    source: str
    guess: bool = False


BALL_DENSITY_KG_M3 = 22.3e-3 / 179.6e-6
"""The paper's ball: 22.3 g in 179.6 cm^3 (paper, Methods: drop test)."""
PU_SOLID_DENSITY_KG_M3 = 1200.0
PU_SOLID_MODULUS_MPA = 45.0
BALL_MODULUS_MPA = PU_SOLID_MODULUS_MPA * (BALL_DENSITY_KG_M3 / PU_SOLID_DENSITY_KG_M3) ** 2

BALL_MODULUS = Input(
    "ball modulus", "[ball] modulus_MPa", round(BALL_MODULUS_MPA, 3), "MPa", 0.15, 1.5,
    "Gibson & Ashby, Cellular Solids (2nd ed.), open-cell scaling E = E_s (rho/rho_s)^2 with flexible PU "
    f"E_s = 45 MPa, rho_s = 1200 kg/m^3, and the paper's ball at {BALL_DENSITY_KG_M3:.0f} kg/m^3")
BALL_POISSON = Input(
    "ball Poisson ratio", "[ball] poisson_ratio", 0.33, "", 0.2, 0.45,
    "Gibson & Ashby, Cellular Solids: about 1/3 for open-cell foams")
BALL_RESTITUTION = Input(
    "ball restitution", "[ball] restitution", 0.5, "", 0.3, 0.7,
    "GUESS: no measurement of a foam ball of this density was found (ISO 8307 rates a foam by a steel "
    "ball's rebound on it, not a foam ball's); half the speed, with a wide range", guess=True)
BALL_RESTITUTION_SPEED = Input(
    "speed at which the restitution holds", "[ball] restitution_speed_m_s", 2.5, "m/s", 2.5, 2.5,
    "the stated speed of the restitution (about a 0.3 m drop); Hunt-Crossley damping makes the restitution "
    "fall with speed")
PLATE_FRICTION = Input(
    "tip friction on the plate", "[plate] friction", 0.3, "", 0.1, 0.5,
    "The Physics Factbook (Elert, 2005): coins on paper 0.28-0.29, cardboard on aluminium 0.43 (static, "
    "inclined plane); sliding friction is lower than static")
PLATE_RESTITUTION = Input(
    "restitution of the leaf on the plate", "[plate] restitution", 0.3, "", 0.0, 0.6,
    "GUESS: paper laminate meeting an aluminium plate; card is lossy (crushes, no rebound to speak of)",
    guess=True)
PLATE_RESTITUTION_SPEED = Input(
    "speed at which the plate restitution holds", "[plate] restitution_speed_m_s", 1.0, "m/s", 1.0, 1.0,
    "the stated speed (about the speed at which O meets the plate)")
LOSS_FACTOR_GUESS = Input(
    "crease loss factor", "[dynamics] loss_factor", 0.1, "", 0.0, 0.5,
    "GUESS when no calibration fits one; thin PET films are often quoted at a few per cent, folded card "
    "creases at tens of per cent", guess=True)
SYNTHETIC_LOSS_RANGE = (0.0, 0.5)
"""A loss factor fitted to synthetic data is made up: it gets the guess's range."""
PAPER_DENSITY = Input(
    "paper / card density", "[[layers]] density_kg_m3", 780.0, "kg/m^3", 700.0, 860.0,
    "Strathmore 500 Series 3-ply Bristol (the paper's card) is sold at 390 g/m^2 for 0.5 mm; "
    "+-10 % for the sheet-to-sheet spread of card")
ADHESIVE_DENSITY = Input(
    "adhesive film density", "[[layers]] density_kg_m3", 1000.0, "kg/m^3", 900.0, 1200.0,
    "GUESS: acrylic pressure-sensitive adhesives are about 0.9-1.2 g/cm^3", guess=True)

ALL = (BALL_MODULUS, BALL_POISSON, BALL_RESTITUTION, BALL_RESTITUTION_SPEED, PLATE_FRICTION, PLATE_RESTITUTION,
       PLATE_RESTITUTION_SPEED, LOSS_FACTOR_GUESS, PAPER_DENSITY, ADHESIVE_DENSITY)
