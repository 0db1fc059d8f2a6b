"""Boundaries: the abstract ``Boundary``, ``Periodic`` and ``LeesEdwards``."""

from ..registry import rebuild
from .base import Boundary, BoundaryKernels
from .lees_edwards import LeesEdwards
from .periodic import Periodic


def from_dict(data):
    """Rebuild a boundary from ``Boundary.to_dict()`` output (a built-in one, or a
    plugin's: ``granflow.registry``)."""
    kind = data.get("type")
    if kind == "Periodic":
        return Periodic()
    if kind == "LeesEdwards":
        return LeesEdwards(shear_rate=data["shear_rate"])
    return rebuild("boundary", data, ("Periodic", "LeesEdwards"))


__all__ = ["Boundary", "BoundaryKernels", "Periodic", "LeesEdwards", "from_dict"]
