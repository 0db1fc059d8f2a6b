"""``LeesEdwards(shear_rate)``: sliding periodic images that drive homogeneous shear.

Lees & Edwards (1972): the image row above sits at (x + shear_offset, y + ly) and
moves with v + (shear_rate * ly, 0); a body leaving through the top re-enters at the
bottom with x -= shear_offset and v_x -= shear_rate * ly (and the reverse at the
bottom). shear_offset = shear_rate * ly * t mod lx.
"""

import attrs
import numba as nb
import numpy as np

from .._validate import finite
from .base import Boundary, BoundaryKernels


@nb.njit
def lees_edwards_image(bp, lx, ly, offset, ky):
    """Image row ky: shifted by (ky * offset, ky * ly), x-velocity by ky * shear_rate * ly."""
    return ky * offset, ky * ly, ky * bp[0] * ly


@attrs.frozen
class LeesEdwards(Boundary):
    """Lees-Edwards boundaries: homogeneous shear, mean flow v_x = shear_rate (y - ly/2).

    Image row ky sits at (x + ky delta + kx lx, y + ky ly) and moves with
    (v_x + ky shear_rate ly, v_y), delta = shear_rate ly t mod lx
    (docs/conventions.md, "Boundaries").

    Parameters
    ----------
    shear_rate : float
        1 / time; the paper's units set it to 1. Default 1.
    """

    _rate: float = attrs.field(default=1.0, alias="shear_rate",
                               converter=lambda g: finite("shear_rate", g))

    @property
    def shear_rate(self):
        return self._rate

    def params(self):
        return np.array([self._rate])

    def kernels(self):
        return BoundaryKernels(lees_edwards_image)

    def to_dict(self):
        return {"type": "LeesEdwards", "shear_rate": self._rate}
