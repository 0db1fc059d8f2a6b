"""``Disk``: a hard disk of diameter D; its contact time is the exact quadratic root.

Smooth disks exchange no torque, so a disk scene compiles no rotation
(``rotating = False``): angles and angular velocities stay as given.
Parameters use the ``FusedDisks`` layout with one centred disk (and its tail
[max |o|, max D, min D] = [0, D, D]).
"""

import math

import attrs
import numba as nb
import numpy as np

from .._validate import positive
from .base import Shape, ShapeKernels
from .disk_pair import translating_root
from .fused_disks import HEADER


@nb.njit
def disk_time_to_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, t_max):
    """Exact earliest root of |r + v t| = (D_a + D_b)/2 in [0, t_max] (inf if none)."""
    sigma = 0.5 * (pa[HEADER + 2] + pb[HEADER + 2])
    return translating_root(rx, ry, vx, vy, sigma * sigma, t_max)


@nb.njit
def disk_gap(pa, pb, rx, ry, tha, thb):
    """|r| - (D_a + D_b)/2 (length)."""
    return math.sqrt(rx * rx + ry * ry) - 0.5 * (pa[HEADER + 2] + pb[HEADER + 2])


@nb.njit
def disk_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb):
    """Normal r/|r| (b into a) and contact arms (radius-weighted point on the centre line)."""
    dist = math.sqrt(rx * rx + ry * ry)
    nx = rx / dist
    ny = ry / dist
    frac = pa[HEADER + 2] / (pa[HEADER + 2] + pb[HEADER + 2])
    cax = -frac * rx
    cay = -frac * ry
    return nx, ny, cax, cay, cax + rx, cay + ry


DISK_KERNELS = ShapeKernels(disk_time_to_contact, disk_contact, disk_gap)


@attrs.frozen(eq=False)
class Disk(Shape):
    """A hard disk (units: D = 1, m = 1 by default); I = m D^2 / 8 (uniform lamina).

    Its contacts do not depend on spin (``rotating = False``): a disk scene compiles no
    rotation.

    Parameters
    ----------
    diameter : float
        D > 0. Default 1.
    mass : float
        m > 0. Default 1.
    """

    rotating = False

    diameter: float = attrs.field(default=1.0, converter=lambda d: positive(
        "diameter", d, "A disk needs a positive diameter."))
    mass: float = attrs.field(default=1.0, converter=lambda m: positive("mass", m))

    @property
    def area(self):
        return math.pi * self.diameter ** 2 / 4.0

    @property
    def moment_of_inertia(self):
        return self.mass * self.diameter ** 2 / 8.0

    @property
    def bounding_radius(self):
        return 0.5 * self.diameter

    @property
    def aspect(self):
        return 0.0

    def params(self):
        return np.array([1.0, self.mass, self.moment_of_inertia, self.bounding_radius,
                         0.0, 0.0, self.diameter, 0.0, self.diameter, self.diameter])

    def kernels(self):
        return DISK_KERNELS

    def to_dict(self):
        return {"type": "Disk", "diameter": self.diameter, "mass": self.mass}

    def disks(self):
        return np.zeros((1, 2)), np.array([self.diameter])
