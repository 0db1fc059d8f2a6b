"""``Periodic``: a plain periodic box (no mean flow)."""

import attrs
import numba as nb
import numpy as np

from .base import Boundary, BoundaryKernels


@nb.njit
def periodic_image(bp, lx, ly, offset, ky):
    """Image row ky of a periodic box: shifted by ky * ly in y, no velocity shift."""
    return 0.0, ky * ly, 0.0


@attrs.frozen
class Periodic(Boundary):
    """Periodic in x and y: images at (x + kx lx, y + ky ly), no mean flow."""

    @property
    def shear_rate(self):
        return 0.0

    def params(self):
        return np.array([0.0])

    def kernels(self):
        return BoundaryKernels(periodic_image)

    def to_dict(self):
        return {"type": "Periodic"}
