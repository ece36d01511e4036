"""Rate terms, one class per term of the balance equations, named after the literature.

:data:`BALANCE_TERMS` is the registry of pair terms the assembler asks, in this order
(the order in which their contributions are summed), which of them act between two
phases (:meth:`Term.declare`). A new term is one module plus one entry here, or, for a
term defined outside the package (a user's script), one :func:`register_term` call.
"""
from .base import Pair, Term
from .conductivity import ArtificialConductivity
from .continuity import Continuity, ContinuityVolume
from .delta_sph import DeltaSPH
from .energy import EnergyEquation, EnergyEquationSymmetric
from .gravity import Gravity
from .interface import PressureGradientInterface
from .momentum import ArtificialViscosity, PressureGradient
from .smoothing import (PressureSmoothing, PressureSmoothingSum, PressureSmoothingSumHydrostatic,
                        PressureSmoothingWalls)
from .viscosity import LaminarViscosity, LaminarViscosityWall
from .viscosity_signal import ArtificialViscositySignal, ViscousHeatingSignal
from .viscosity_switch import ArtificialViscositySwitch, ViscousHeatingSwitch
from .xsph import XSPH

BALANCE_TERMS: list[type[Term]] = [
    Continuity,
    ContinuityVolume,
    PressureGradient,
    PressureGradientInterface,
    ArtificialViscosity,
    ArtificialViscositySwitch,
    ArtificialViscositySignal,
    LaminarViscosityWall,
    LaminarViscosity,
    EnergyEquation,
    EnergyEquationSymmetric,
    ViscousHeatingSwitch,
    ViscousHeatingSignal,
    ArtificialConductivity,
    XSPH,
    DeltaSPH,
]


def register_term(cls: type[Term]) -> type[Term]:
    """Append a pair term class to :data:`BALANCE_TERMS` (usable as a decorator). Its
    ``key`` must be new: scene files name it in ``[phases.<name>.terms]``."""
    if not cls.key or any(c.key == cls.key for c in BALANCE_TERMS):
        raise ValueError(f"register_term: {cls.__name__} needs a key of its own, got {cls.key!r}")
    BALANCE_TERMS.append(cls)
    return cls


def balance_term(key: str) -> type[Term]:
    """The registered pair term with this scene-file key."""
    for cls in BALANCE_TERMS:
        if cls.key == key:
            return cls
    known = ", ".join(repr(c.key) for c in BALANCE_TERMS)
    raise KeyError(f"unknown term {key!r} (known: {known})")


__all__ = [
    "Term", "Pair", "BALANCE_TERMS", "balance_term", "register_term", "Continuity", "ContinuityVolume",
    "EnergyEquation", "EnergyEquationSymmetric", "Gravity", "ArtificialViscosity", "PressureGradient",
    "PressureGradientInterface", "PressureSmoothing", "PressureSmoothingSum",
    "PressureSmoothingSumHydrostatic", "PressureSmoothingWalls", "LaminarViscosity",
    "LaminarViscosityWall", "XSPH", "ArtificialViscositySwitch",
    "ViscousHeatingSwitch", "ArtificialViscositySignal", "ViscousHeatingSignal",
]
