"""Hard body shapes: the abstract ``Shape`` and the built-in ``Disk`` and ``FusedDisks``."""

from ..registry import rebuild
from .base import Shape, ShapeKernels
from .disk import Disk
from .fused_disks import FusedDisks


def from_dict(data):
    """Rebuild a shape from ``Shape.to_dict()`` output (a built-in one, or a plugin's:
    ``granflow.registry``)."""
    kind = data.get("type")
    if kind == "Disk":
        return Disk(diameter=data["diameter"], mass=data.get("mass", 1.0))
    if kind == "FusedDisks":
        return FusedDisks(offsets=data["offsets"], diameters=data["diameters"],
                          mass=data.get("mass", 1.0),
                          moment_of_inertia=data.get("moment_of_inertia"))
    return rebuild("shape", data, ("Disk", "FusedDisks"))


__all__ = ["Shape", "ShapeKernels", "Disk", "FusedDisks", "from_dict"]
