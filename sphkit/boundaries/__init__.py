"""Wall models. Every model implements :class:`~sphkit.boundaries.base.BoundaryModel`."""
from .base import BoundaryModel
from .dummy import DummyParticles

__all__ = ["BoundaryModel", "DummyParticles"]
