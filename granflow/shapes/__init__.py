"""Hard body shapes: the abstract ``Shape`` and the built-in ``Disk`` and ``FusedDisks``."""

from ..registry import rebuild, register
from .base import Shape, ShapeKernels
from .disk import Disk
from .fused_disks import FusedDisks


for _cls in (Disk, FusedDisks):
    register(_cls)


def from_dict(data):
    """Rebuild a shape from ``Shape.to_dict()`` output (a built-in one or a registered
    plugin's: ``granflow.registry.rebuild``)."""
    return rebuild("shape", data)


__all__ = ["Shape", "ShapeKernels", "Disk", "FusedDisks", "from_dict"]
