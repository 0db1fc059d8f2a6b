"""Boundaries: the abstract ``Boundary``, ``Periodic`` and ``LeesEdwards``."""

from ..errors import ParameterError
from .base import Boundary, BoundaryKernels
from .lees_edwards import LeesEdwards
from .periodic import Periodic


def from_dict(data):
    """Rebuild a built-in boundary from ``Boundary.to_dict()`` output."""
    kind = data.get("type")
    if kind == "Periodic":
        return Periodic()
    if kind == "LeesEdwards":
        return LeesEdwards(shear_rate=data["shear_rate"])
    raise ParameterError(f"unknown boundary type {kind!r}")


__all__ = ["Boundary", "BoundaryKernels", "Periodic", "LeesEdwards", "from_dict"]
