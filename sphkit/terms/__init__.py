"""Rate terms, one class per term of the balance equations, named after the literature."""
from .base import Term
from .continuity import Continuity, ContinuityVolume
from .energy import EnergyEquation
from .gravity import Gravity
from .momentum import ArtificialViscosity, PressureGradient
from .smoothing import (PressureSmoothing, PressureSmoothingSum, PressureSmoothingSumHydrostatic,
                        PressureSmoothingWalls)
from .viscosity import LaminarViscosity, LaminarViscosityWall
from .xsph import XSPH

__all__ = [
    "Term", "Continuity", "ContinuityVolume", "EnergyEquation", "Gravity", "ArtificialViscosity",
    "PressureGradient", "PressureSmoothing", "PressureSmoothingSum", "PressureSmoothingSumHydrostatic",
    "PressureSmoothingWalls", "LaminarViscosity",
    "LaminarViscosityWall", "XSPH",
]
