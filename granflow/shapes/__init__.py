"""Hard body shapes: the abstract ``Shape`` and the built-in ``Disk`` and ``FusedDisks``."""

from ..errors import ParameterError
from .base import Shape, ShapeKernels
from .disk import Disk
from .fused_disks import FusedDisks


def from_dict(data):
    """Rebuild a built-in shape from ``Shape.to_dict()`` output."""
    kind = data.get("type")
    if kind == "Disk":
        return Disk(diameter=data["diameter"], mass=data.get("mass", 1.0))
    if kind == "FusedDisks":
        return FusedDisks(offsets=data["offsets"], diameters=data["diameters"],
                          mass=data.get("mass", 1.0),
                          moment_of_inertia=data.get("moment_of_inertia"))
    raise ParameterError(f"unknown shape type {kind!r}; expected 'Disk' or 'FusedDisks'")


__all__ = ["Shape", "ShapeKernels", "Disk", "FusedDisks", "from_dict"]
