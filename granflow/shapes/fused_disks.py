"""``FusedDisks``: a rigid union of disks, and ``FusedDisks.dumbbell``, the paper's body.

Parameter array (``params()``), shared with ``Disk``:
``[k, mass, moment_of_inertia, bounding_radius, ox_0, oy_0, D_0, ..., ox_k-1, oy_k-1, D_k-1]``
(body-frame offsets of the disk centres from the centre of mass, and diameters).

Two bodies touch when any of their disk pairs touches; ``fused_time_to_contact`` finds
the earliest such time with one guaranteed-earliest search over all pairs at once.
"""

import math

import attrs
import numba as nb
import numpy as np

from .._validate import finite, positive
from ..errors import ParameterError
from .base import Shape, ShapeKernels
from .disk_pair import (APPROACH_TOL, F_TOL, pair_gap, safe_step, translating_root,
                        turned)
from .disk_union import union_moments

HEADER = 4  # k, mass, inertia, bounding radius


@nb.njit
def fused_time_to_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, t_max):
    """Earliest contact time of two rigid disk unions (Shape kernel contract).

    Without rotation: the smallest exact quadratic root over all disk pairs. With
    rotation, one search over all disk pairs at once (every pair's f evaluated from
    the same two rotations per step, each turned from the start angle by ``turned``),
    which is Frenkel's search applied to min_pq f_pq(t): inside the window
    |r + v t| <= reach (no disk pair touches outside it; reach = max sigma + max |a| +
    max |b|), |d| <= reach + max |a| + max |b| and |d''| <= A = wa^2 max|a| + wb^2 max|b|,
    so every pair has f'' = 2 |d'|^2 + 2 d . d'' >= -F2, F2 = 2 (reach + max |a| +
    max |b|) A. From t no pair's root lies before t + s, s the smallest over pairs of
    the positive root of f + f' s - F2 s^2 / 2 (Newton from above near a simple root);
    a pair's root is solved for only if its bound is negative at the smallest s so far.
    Contact: some pair with f <= F_TOL sigma^2 and approaching. A pair within that
    tolerance but not approaching (grazing, or a rounding-deep overlap receding) is
    stepped past keeping f > -F_TOL sigma^2, by at least
    sqrt(2 F_TOL sigma_min^2 / (2 V^2 + F2)), V = |v| + |wa| max|a| + |wb| max|b|
    (|f''| <= 2 V^2 + F2, so a pair not approaching loses at most about F_TOL sigma^2
    in that step).
    A deeper overlap receding (which only an approximate integrator leaves, e.g.
    Retrospective with a fixed step) cannot turn into an approach before f' has
    fallen to the approach threshold (f'' >= -F2), so it is stepped by
    (f' + threshold) / F2 (at least the smallest step), not crawled through.
    """
    ka = int(pa[0])
    kb = int(pb[0])
    la = 0.0
    lb = 0.0
    sig_max = 0.0
    sig_min = math.inf
    for p in range(ka):
        ax = pa[HEADER + 3 * p]
        ay = pa[HEADER + 3 * p + 1]
        la = max(la, math.sqrt(ax * ax + ay * ay))
        for q in range(kb):
            sigma = 0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2])
            sig_max = max(sig_max, sigma)
            sig_min = min(sig_min, sigma)
    for q in range(kb):
        bx = pb[HEADER + 3 * q]
        by = pb[HEADER + 3 * q + 1]
        lb = max(lb, math.sqrt(bx * bx + by * by))
    spin = abs(wa) * la + abs(wb) * lb
    v2 = vx * vx + vy * vy
    vmax = math.sqrt(v2) + spin
    reach = sig_max + la + lb
    f2 = 2.0 * (reach + la + lb) * (wa * wa * la + wb * wb * lb)
    if spin == 0.0 or f2 == 0.0:  # no rotation, or so slow that its bound underflows
        best = math.inf
        ca, sa = math.cos(tha), math.sin(tha)
        cb, sb = math.cos(thb), math.sin(thb)
        for p in range(ka):
            ax = pa[HEADER + 3 * p]
            ay = pa[HEADER + 3 * p + 1]
            for q in range(kb):
                bx = pb[HEADER + 3 * q]
                by = pb[HEADER + 3 * q + 1]
                sigma = 0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2])
                t = translating_root(rx + ca * ax - sa * ay - (cb * bx - sb * by),
                                     ry + sa * ax + ca * ay - (sb * bx + cb * by),
                                     vx, vy, sigma * sigma, t_max)
                best = min(best, t)
        return best
    lo = 0.0
    hi = t_max
    r2 = rx * rx + ry * ry
    if v2 > 0.0:
        rv = rx * vx + ry * vy
        disc = rv * rv - v2 * (r2 - reach * reach)
        if disc < 0.0:
            return math.inf
        sq = math.sqrt(disc)
        t_out = (-rv + sq) / v2
        if t_out < 0.0:
            return math.inf
        lo = max(lo, (-rv - sq) / v2)
        hi = min(hi, t_out)
    elif r2 > reach * reach:
        return math.inf
    if lo > hi:
        return math.inf
    min_step = math.sqrt(2.0 * F_TOL * sig_min * sig_min / (2.0 * vmax * vmax + f2))
    ca0, sa0 = math.cos(tha), math.sin(tha)
    cb0, sb0 = math.cos(thb), math.sin(thb)
    t = lo
    while t <= hi:
        ca, sa = turned(ca0, sa0, wa * t)
        cb, sb = turned(cb0, sb0, wb * t)
        step = math.inf
        for p in range(ka):
            pax = ca * pa[HEADER + 3 * p] - sa * pa[HEADER + 3 * p + 1]
            pay = sa * pa[HEADER + 3 * p] + ca * pa[HEADER + 3 * p + 1]
            for q in range(kb):
                pbx = cb * pb[HEADER + 3 * q] - sb * pb[HEADER + 3 * q + 1]
                pby = sb * pb[HEADER + 3 * q] + cb * pb[HEADER + 3 * q + 1]
                sigma = 0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2])
                dx = rx + vx * t + pax - pbx
                dy = ry + vy * t + pay - pby
                # d' = v + wa x (R a) - wb x (R b), with w x p = (-w p_y, w p_x)
                f = dx * dx + dy * dy - sigma * sigma
                fp = 2.0 * (dx * (vx - wa * pay + wb * pby) + dy * (vy + wa * pax - wb * pbx))
                f_tol = F_TOL * sigma * sigma
                if f <= f_tol:
                    approach = APPROACH_TOL * 2.0 * sigma * vmax
                    if fp < -approach:
                        return t
                    if f + f_tol > 0.0:
                        s = safe_step(f + f_tol, fp, f2)
                    else:  # overlapping, receding: not before f' can fall to -approach
                        s = (fp + approach) / f2
                    step = min(step, max(s, min_step))
                elif step == math.inf or f + step * (fp - 0.5 * f2 * step) < 0.0:
                    # this pair's root s comes before the step so far (its lower bound
                    # f + f' s - F2 s^2 / 2 is negative there): only then solve for s
                    step = min(step, safe_step(f, fp, f2))
        t += step
    return math.inf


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


CONTACT_BAND = 1e-9  # disk pairs within this gap (x sigma) of the closest one touch too


@nb.njit
def fused_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb):
    """Normal (b into a) and contact arms of the touching disk pair.

    Among the disk pairs whose gap is within CONTACT_BAND sigma of the smallest (two
    can touch at once where a body is concave), the one approaching fastest; so the
    pair executed is the pair the prediction found approaching. The contact point
    lies on the line of the two disk centres, dividing it in the ratio of the radii
    (exactly on both surfaces when they touch).
    """
    ka = int(pa[0])
    kb = int(pb[0])
    ca, sa = math.cos(tha), math.sin(tha)
    cb, sb = math.cos(thb), math.sin(thb)
    g_min = math.inf
    for p in range(ka):
        for q in range(kb):
            g = _pair_state(pa, pb, p, q, rx, ry, vx, vy, ca, sa, wa, cb, sb, wb)[0]
            g_min = min(g_min, g)
    best_speed = math.inf
    best_p = 0
    best_q = 0
    for p in range(ka):
        for q in range(kb):
            g, speed, sigma, dx, dy, pax, pay = _pair_state(pa, pb, p, q, rx, ry, vx, vy,
                                                             ca, sa, wa, cb, sb, wb)
            if g <= g_min + CONTACT_BAND * sigma and speed < best_speed:
                best_speed = speed
                best_p = p
                best_q = q
    g, speed, sigma, dx, dy, pax, pay = _pair_state(pa, pb, best_p, best_q, rx, ry, vx, vy,
                                                     ca, sa, wa, cb, sb, wb)
    dist = g + sigma
    nx = dx / dist
    ny = dy / dist
    # contact point relative to a's centre: a's disk centre minus the part of d on
    # a's side, d * Da / (Da + Db)
    frac = pa[HEADER + 3 * best_p + 2] / (2.0 * sigma)
    cax = pax - frac * dx
    cay = pay - frac * dy
    return nx, ny, cax, cay, cax + rx, cay + ry


@nb.njit(inline="always")
def _pair_state(pa, pb, p, q, rx, ry, vx, vy, ca, sa, wa, cb, sb, wb):
    """Gap, normal speed d|d|/dt, sigma, d and a's rotated offset for disk pair (p, q)."""
    ax = pa[HEADER + 3 * p]
    ay = pa[HEADER + 3 * p + 1]
    bx = pb[HEADER + 3 * q]
    by = pb[HEADER + 3 * q + 1]
    pax = ca * ax - sa * ay
    pay = sa * ax + ca * ay
    pbx = cb * bx - sb * by
    pby = sb * bx + cb * by
    sigma = 0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2])
    dx = rx + pax - pbx
    dy = ry + pay - pby
    dist = math.sqrt(dx * dx + dy * dy)
    speed = (dx * (vx - wa * pay + wb * pby) + dy * (vy + wa * pax - wb * pbx)) / dist
    return dist - sigma, speed, sigma, dx, dy, pax, pay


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
