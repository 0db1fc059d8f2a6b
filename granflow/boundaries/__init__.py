"""Boundaries: the abstract ``Boundary``, ``Periodic`` and ``LeesEdwards``."""

from ..registry import rebuild, register
from .base import Boundary, BoundaryKernels
from .lees_edwards import LeesEdwards
from .periodic import Periodic


for _cls in (Periodic, LeesEdwards):
    register(_cls)


def from_dict(data):
    """Rebuild a boundary from ``Boundary.to_dict()`` output (a built-in one or a registered
    plugin's: ``granflow.registry.rebuild``)."""
    return rebuild("boundary", data)


__all__ = ["Boundary", "BoundaryKernels", "Periodic", "LeesEdwards", "from_dict"]
