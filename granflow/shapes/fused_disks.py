"""``FusedDisks``: a rigid union of disks, and ``FusedDisks.dumbbell``, the paper's body.

Parameter array (``params()``), shared with ``Disk``:
``[k, mass, moment_of_inertia, bounding_radius, ox_0, oy_0, D_0, ..., ox_k-1, oy_k-1, D_k-1]``
(body-frame offsets of the disk centres from the centre of mass, and diameters).

Two bodies touch when any of their disk pairs touches; the time to contact is the
earliest over all pairs of ``disk_pair.pair_time_to_contact`` (each provably the
earliest root of its pair), each searched only up to the best time found so far.
"""

import math

import attrs
import numba as nb
import numpy as np

from .._validate import finite, positive
from ..errors import ParameterError
from .base import Shape, ShapeKernels
from .disk_pair import pair_gap, pair_time_to_contact, rotate
from .disk_union import union_moments

HEADER = 4  # k, mass, inertia, bounding radius


@nb.njit(inline="always")
def _disk_pair(pa, pb, k):
    """Offsets (ax, ay, bx, by) and contact distance sigma of disk pair k = p * kb + q."""
    kb = int(pb[0])
    p = k // kb
    q = k - p * kb
    return (pa[HEADER + 3 * p], pa[HEADER + 3 * p + 1], pb[HEADER + 3 * q],
            pb[HEADER + 3 * q + 1],
            0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2]))


@nb.njit
def fused_time_to_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, t_max):
    """Earliest contact time of two rigid disk unions (Shape kernel contract).

    The disk pair closest now is searched first; every other pair is skipped when its
    current gap g cannot close before the best time so far (|dg/dt| <= |v| +
    |wa| |a| + |wb| |b|), else searched only up to that time.
    """
    npairs = int(pa[0]) * int(pb[0])
    ca, sa = math.cos(tha), math.sin(tha)
    cb, sb = math.cos(thb), math.sin(thb)
    speed = math.sqrt(vx * vx + vy * vy)
    first = 0
    g_first = math.inf
    for k in range(npairs):
        g = _gap_now(pa, pb, k, rx, ry, ca, sa, cb, sb)
        if g < g_first:
            g_first = g
            first = k
    ax, ay, bx, by, sigma = _disk_pair(pa, pb, first)
    best = pair_time_to_contact(rx, ry, vx, vy, ax, ay, tha, wa, bx, by, thb, wb, sigma,
                                t_max)
    for k in range(npairs):
        if k == first:
            continue
        limit = best if best < t_max else t_max
        ax, ay, bx, by, sigma = _disk_pair(pa, pb, k)
        bound = speed + abs(wa) * math.sqrt(ax * ax + ay * ay) + abs(wb) * math.sqrt(
            bx * bx + by * by)
        if _gap_now(pa, pb, k, rx, ry, ca, sa, cb, sb) > bound * limit:
            continue
        t = pair_time_to_contact(rx, ry, vx, vy, ax, ay, tha, wa, bx, by, thb, wb, sigma,
                                 limit)
        if t < best:
            best = t
    return best


@nb.njit(inline="always")
def _gap_now(pa, pb, k, rx, ry, ca, sa, cb, sb):
    """Current gap of disk pair k, given cos and sin of both bodies' angles."""
    ax, ay, bx, by, sigma = _disk_pair(pa, pb, k)
    dx = rx + ca * ax - sa * ay - (cb * bx - sb * by)
    dy = ry + sa * ax + ca * ay - (sb * bx + cb * by)
    return math.sqrt(dx * dx + dy * dy) - sigma


@nb.njit
def fused_gap(pa, pb, rx, ry, tha, thb):
    """Smallest signed surface gap over all disk pairs (length)."""
    best = math.inf
    for p in range(int(pa[0])):
        for q in range(int(pb[0])):
            sigma = 0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2])
            g, _, _ = pair_gap(rx, ry, pa[HEADER + 3 * p], pa[HEADER + 3 * p + 1], tha,
                               pb[HEADER + 3 * q], pb[HEADER + 3 * q + 1], thb, sigma)
            if g < best:
                best = g
    return best


@nb.njit
def fused_contact(pa, pb, rx, ry, tha, thb):
    """Normal (b into a) and contact arms of the touching disk pair (smallest gap).

    The contact point lies on the line of the two disk centres, dividing it in the
    ratio of the radii (exactly on both surfaces when they touch).
    """
    best = math.inf
    nx = 1.0
    ny = 0.0
    cax = 0.0
    cay = 0.0
    for p in range(int(pa[0])):
        da = pa[HEADER + 3 * p + 2]
        for q in range(int(pb[0])):
            db = pb[HEADER + 3 * q + 2]
            sigma = 0.5 * (da + db)
            g, dx, dy = pair_gap(rx, ry, pa[HEADER + 3 * p], pa[HEADER + 3 * p + 1], tha,
                                 pb[HEADER + 3 * q], pb[HEADER + 3 * q + 1], thb, sigma)
            if g < best:
                best = g
                dist = g + sigma
                nx = dx / dist
                ny = dy / dist
                pax, pay = rotate(tha, pa[HEADER + 3 * p], pa[HEADER + 3 * p + 1])
                # contact point relative to a's centre: a's disk centre minus the part
                # of d on a's side, d * Da / (Da + Db)
                frac = da / (da + db)
                cax = pax - frac * dx
                cay = pay - frac * dy
    return nx, ny, cax, cay, cax + rx, cay + ry


FUSED_KERNELS = ShapeKernels(fused_time_to_contact, fused_contact, fused_gap)


def _as_offsets(offsets):
    arr = np.asarray(offsets, dtype=float)
    if arr.ndim == 1 and arr.size == 2:
        arr = arr.reshape(1, 2)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ParameterError(
            f"offsets must have shape (k, 2) with k >= 1, got shape {arr.shape}; "
            "give one (x, y) body-frame centre per disk")
    if not np.all(np.isfinite(arr)):
        raise ParameterError("offsets must be finite numbers")
    return arr


@attrs.frozen(eq=False)
class FusedDisks(Shape):
    """A rigid union of disks (units: disk diameter D = 1, mass m = 1 by default).

    ``offsets`` (k, 2): body-frame centres of the disks measured from the body's
    reference point, which is its position, the point it rotates about, and is taken
    as its centre of mass. ``diameters``: one number or k numbers.

    The default moment of inertia is that of a uniform lamina of mass m filling the
    union, I = (m / A) iint_union (x^2 + y^2) dA, computed exactly by Green's theorem on
    the boundary arcs (``granflow.shapes.disk_union``); for the dumbbell of two disks of
    diameter D at distance L >= D this is I = m (D^2/8 + L^2/4). The reference point must
    then be the lamina's centroid; a body whose disks are not centred on it (for example
    one off-centre disk) is valid when ``moment_of_inertia`` is given explicitly.
    """

    offsets: np.ndarray = attrs.field(converter=_as_offsets)
    diameters: np.ndarray = attrs.field(default=1.0)
    mass: float = attrs.field(default=1.0, converter=lambda m: positive("mass", m))
    moment_of_inertia: float = attrs.field(default=None)
    area: float = attrs.field(init=False)
    bounding_radius: float = attrs.field(init=False)

    def __attrs_post_init__(self):
        k = len(self.offsets)
        d = np.broadcast_to(np.asarray(self.diameters, dtype=float), (k,)).copy() \
            if np.ndim(self.diameters) == 0 or np.size(self.diameters) == k else None
        if d is None:
            raise ParameterError(
                f"diameters must be one number or {k} numbers (one per disk), "
                f"got {self.diameters!r}")
        for x in d:
            positive("disk diameter", x, "Every disk needs a positive diameter.")
        object.__setattr__(self, "diameters", d)
        self.offsets.setflags(write=False)
        d.setflags(write=False)
        area, xc, yc, jj = union_moments(self.offsets, 0.5 * d)
        object.__setattr__(self, "area", float(area))
        radius = float(np.max(np.hypot(self.offsets[:, 0], self.offsets[:, 1]) + 0.5 * d))
        object.__setattr__(self, "bounding_radius", radius)
        if self.moment_of_inertia is None:
            scale = max(radius, 1e-300)
            if math.hypot(xc, yc) > 1e-9 * scale:
                raise ParameterError(
                    f"the union of these disks has its centroid at ({xc:.6g}, {yc:.6g}), "
                    "not at the reference point (0, 0): shift the offsets by minus the "
                    "centroid, or give moment_of_inertia explicitly for a body whose "
                    "centre of mass is not the lamina's centroid")
            inertia = self.mass * jj / area
        else:
            inertia = positive("moment_of_inertia", self.moment_of_inertia)
        object.__setattr__(self, "moment_of_inertia", float(inertia))

    @classmethod
    def dumbbell(cls, aspect, diameter=1.0, mass=1.0):
        """The paper's dumbbell: two disks of diameter D whose centres are L = aspect * D
        apart, at body-frame offsets (+-L/2, 0). aspect = 0 is a disk (of diameter D)."""
        aspect = finite("aspect", aspect)
        if aspect < 0.0:
            raise ParameterError(
                f"aspect (L/D) must be >= 0, got {aspect!r}; aspect = 0 is a disk, "
                "the paper uses 0 <= L/D <= 1")
        diameter = positive("diameter", diameter)
        half = 0.5 * aspect * diameter
        return cls(offsets=[[-half, 0.0], [half, 0.0]], diameters=diameter, mass=mass)

    @property
    def aspect(self):
        """L/D for a two-disk body of equal diameters, else nan."""
        if len(self.offsets) == 2 and self.diameters[0] == self.diameters[1]:
            return float(np.hypot(*(self.offsets[1] - self.offsets[0])) / self.diameters[0])
        return math.nan

    def params(self):
        k = len(self.offsets)
        out = np.empty(HEADER + 3 * k)
        out[:HEADER] = (k, self.mass, self.moment_of_inertia, self.bounding_radius)
        out[HEADER:] = np.column_stack([self.offsets, self.diameters]).ravel()
        return out

    def kernels(self):
        return FUSED_KERNELS

    def to_dict(self):
        return {"type": "FusedDisks", "offsets": self.offsets.tolist(),
                "diameters": self.diameters.tolist(), "mass": self.mass,
                "moment_of_inertia": self.moment_of_inertia}

    def disks(self):
        return np.array(self.offsets), np.array(self.diameters)
