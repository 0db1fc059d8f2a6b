"""``FusedDisks``: a rigid union of disks, and ``FusedDisks.dumbbell``, the paper's body.

Parameter array (``params()``), shared with ``Disk``:
``[k, mass, moment_of_inertia, bounding_radius, ox_0, oy_0, D_0, ..., ox_k-1, oy_k-1, D_k-1,
max |o|, max D, min D]`` (body-frame offsets of the disk centres from the centre of
mass, and diameters; then the largest offset length and the largest and smallest
diameter, which the kernels would otherwise recompute at every call).

Two bodies touch when any of their disk pairs touches; ``fused_time_to_contact`` finds
the earliest such time with one guaranteed-earliest search over all pairs at once, and
``fused_earliest_contact`` runs that search for many candidate partners of one body at
once, best first (each candidate's steps exactly those of ``fused_time_to_contact``).
"""

import math

import attrs
import numba as nb
import numpy as np

from .._validate import finite, positive
from ..errors import ParameterError
from .base import EARLIEST_CONTACT_WORK_COLS, Shape, ShapeKernels
from .disk_pair import (APPROACH_TOL, F_TOL, pair_gap, safe_step, translating_root,
                        turned)
from .disk_union import union_moments

HEADER = 4  # k, mass, inertia, bounding radius


@nb.njit(inline="always")
def _extents(pa, pb):
    """la = max |a|, lb = max |b| (disk-centre offsets) and the largest and smallest
    sigma over all disk pairs, from the parameters' tail (exactly the maximum and
    minimum over pairs of (D_p + D_q) / 2: rounding is monotonic)."""
    ta = HEADER + 3 * int(pa[0])
    tb = HEADER + 3 * int(pb[0])
    return (pa[ta], pb[tb], 0.5 * (pa[ta + 1] + pb[tb + 1]),
            0.5 * (pa[ta + 2] + pb[tb + 2]))


def params_tail(offsets, diameters):
    """[max |o|, max D, min D] (the end of the parameter array; |o| rounded as the
    kernels would compute it, sqrt(ox * ox + oy * oy))."""
    arm = max([0.0] + [math.sqrt(float(x) * float(x) + float(y) * float(y))
                       for x, y in offsets])
    return [arm, float(np.max(diameters)), float(np.min(diameters))]


@nb.njit(inline="always")
def _bounds(vx, vy, wa, wb, la, lb, reach):
    """Spin part of the speed bound, |v|^2, the speed bound V and the bound F2."""
    spin = abs(wa) * la + abs(wb) * lb
    v2 = vx * vx + vy * vy
    return spin, v2, math.sqrt(v2) + spin, 2.0 * (reach + la + lb) * (wa * wa * la
                                                                       + wb * wb * lb)


@nb.njit(inline="always")
def _translating_min(pa, pb, rx, ry, vx, vy, ca, sa, cb, sb, t_max):
    """Smallest exact quadratic root over all disk pairs (bodies not rotating)."""
    best = math.inf
    for p in range(int(pa[0])):
        ax = pa[HEADER + 3 * p]
        ay = pa[HEADER + 3 * p + 1]
        for q in range(int(pb[0])):
            bx = pb[HEADER + 3 * q]
            by = pb[HEADER + 3 * q + 1]
            sigma = 0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2])
            t = translating_root(rx + ca * ax - sa * ay - (cb * bx - sb * by),
                                 ry + sa * ax + ca * ay - (sb * bx + cb * by),
                                 vx, vy, sigma * sigma, t_max)
            best = min(best, t)
    return best


@nb.njit(inline="always")
def _window(rx, ry, vx, vy, v2, reach, t_max):
    """[lo, hi]: the part of [0, t_max] in which |r + v t| <= reach (lo > hi if none)."""
    lo = 0.0
    hi = t_max
    r2 = rx * rx + ry * ry
    if v2 > 0.0:
        rv = rx * vx + ry * vy
        disc = rv * rv - v2 * (r2 - reach * reach)
        if disc < 0.0:
            return math.inf, -math.inf
        sq = math.sqrt(disc)
        t_out = (-rv + sq) / v2
        if t_out < 0.0:
            return math.inf, -math.inf
        lo = max(lo, (-rv - sq) / v2)
        hi = min(hi, t_out)
    elif r2 > reach * reach:
        return math.inf, -math.inf
    return lo, hi


PAUSED = 0   # ``_advance`` stopped where the caller's bound passed its limit
TOUCHES = 1  # a disk pair touches and approaches at the returned time
LEFT = 2     # the search left the window [., hi] without a contact


@nb.njit(inline="always")
def _advance(pa, pb, rx, ry, vx, vy, ca0, sa0, wa, cb0, sb0, wb, t, hi, f2, vmax, min_step,
             floor, limit):
    """The search of ``fused_time_to_contact`` from time t: (t, TOUCHES, steps) at the
    first contact, (t, LEFT, steps) once t > hi, or (t, PAUSED, steps) before a step
    from a t whose bound max(t, floor) exceeds limit (resume from that t). A step
    evaluates every disk pair at one time (the loop is not split into functions taking
    the arrays: numba would count references to them at every step)."""
    n = 0
    while t <= hi:
        if max(t, floor) > limit:
            return t, PAUSED, n
        n += 1
        ca, sa = turned(ca0, sa0, wa * t)
        cb, sb = turned(cb0, sb0, wb * t)
        step = math.inf
        for p in range(int(pa[0])):
            pax = ca * pa[HEADER + 3 * p] - sa * pa[HEADER + 3 * p + 1]
            pay = sa * pa[HEADER + 3 * p] + ca * pa[HEADER + 3 * p + 1]
            for q in range(int(pb[0])):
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
                        return t, TOUCHES, n
                    if f + f_tol > 0.0:
                        s = safe_step(f + f_tol, fp, f2)
                    else:  # overlapping, receding: not before f' can fall to -approach
                        s = (fp + approach) / f2
                    step = min(step, max(s, min_step))
                else:
                    # every pair's step is solved for: the pairs are independent, so the
                    # square roots and divisions overlap (skipping pairs whose bound is
                    # still positive at the smallest step so far chains them; a few per
                    # cent, docs/performance.md, "Why the engine is built as it is")
                    step = min(step, safe_step(f, fp, f2))
        t += step
    return t, LEFT, n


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
    the positive root of f + f' s - F2 s^2 / 2 (Newton from above near a simple root).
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
    la, lb, sig_max, sig_min = _extents(pa, pb)
    reach = sig_max + la + lb
    spin, v2, vmax, f2 = _bounds(vx, vy, wa, wb, la, lb, reach)
    if spin == 0.0 or f2 == 0.0:  # no rotation, or so slow that its bound underflows
        return _translating_min(pa, pb, rx, ry, vx, vy, math.cos(tha), math.sin(tha),
                                math.cos(thb), math.sin(thb), t_max)
    lo, hi = _window(rx, ry, vx, vy, v2, reach, t_max)
    if lo > hi:
        return math.inf
    min_step = math.sqrt(2.0 * F_TOL * sig_min * sig_min / (2.0 * vmax * vmax + f2))
    ca0, sa0 = math.cos(tha), math.sin(tha)
    cb0, sb0 = math.cos(thb), math.sin(thb)
    t, status, _ = _advance(pa, pb, rx, ry, vx, vy, ca0, sa0, wa, cb0, sb0, wb, lo, hi, f2,
                            vmax, min_step, 0.0, math.inf)
    return t if status == TOUCHES else math.inf


# columns of the work array of ``fused_earliest_contact`` (one row per candidate row)
W_KEY = 0       # proven lower bound of the row's contact time (inf: out of the search)
W_T = 1         # the row's search time (its contact time once W_STATE is RESOLVED)
W_HI = 2        # end of its window
W_F2 = 3        # its bound F2
W_VMAX = 4      # its speed bound V
W_MIN_STEP = 5  # its smallest step
W_CB = 6        # cos and sin of its thb
W_SB = 7
W_STATE = 8     # NEW, SEARCHING, RESOLVED (translating: W_T is its contact) or OUT
W_STEPS = 9     # search steps (evaluations of all disk pairs at one time) taken by it
BATCH_WORK_COLS = 10
assert BATCH_WORK_COLS <= EARLIEST_CONTACT_WORK_COLS  # what the engine provides
NEW = 0.0
SEARCHING = 1.0
RESOLVED = 2.0
OUT = 3.0


@nb.njit
def fused_earliest_contact(pa, pb, tha, wa, cand, n_cand, t_max, work):
    """The candidate that touches body a first, and when (batched time_to_contact).

    ``cand`` rows 0 .. n_cand - 1 are candidates b, columns [t_in, rx, ry, vx, vy, thb,
    wb] (relative quantities "a minus b" as ``fused_time_to_contact`` takes them; body
    a's angle tha and angular velocity wa are shared, ``pb`` is the parameter array of
    every b); t_in, a lower bound of the row's contact time or <= 0 if none is known
    (e.g. the time its bounding circle comes within range), orders and prunes the
    search (a t_in too large by some delta can make the result up to delta late).
    Columns from 7 on are the caller's; ``cand`` is only read (rows stay in place).
    ``work``: float64 scratch of shape (len(cand), BATCH_WORK_COLS), set up by every
    call; afterwards work[r, W_STEPS] holds the search steps row r took (0 for a row
    never searched). t_max >= 0 (may be inf).

    Returns (k, t): the row touching earliest in [0, t_max] and t, equal bit for bit to
    ``fused_time_to_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, t_max)`` of row k,
    with no row's smaller; (-1, inf) if none touches by t_max. Each row runs exactly the
    single kernel's step sequence (whose steps do not depend on t_max), best first: its
    search time is a proven lower bound of its contact, and the row with the smallest
    bound max(search time, t_in) is always the one advanced (until it passes the
    runner-up's), so the first row to find a contact touches first, and no row is
    searched beyond that contact. A row is set up (window, F2, cos and sin of thb) only
    when it is first advanced; body a's part (la, sigmas, cos and sin of tha) once.
    """
    la, lb, sig_max, sig_min = _extents(pa, pb)
    reach = sig_max + la + lb
    ca0 = math.cos(tha)
    sa0 = math.sin(tha)
    for r in range(n_cand):
        key = max(cand[r, 0], 0.0)
        work[r, W_KEY] = key if key <= t_max else math.inf
        work[r, W_STATE] = NEW
        work[r, W_STEPS] = 0.0
    while True:
        # the row of the smallest bound, and the runner-up's bound
        k = -1
        k_min = math.inf
        k_next = math.inf
        for r in range(n_cand):  # without branches: which row wins is unpredictable
            key = work[r, W_KEY]
            k_next = min(k_next, max(k_min, key))
            k = r if key < k_min else k
            k_min = min(k_min, key)
        if k < 0:
            return -1, math.inf
        state = work[k, W_STATE]
        if state == RESOLVED:
            return k, work[k, W_T]
        rx = cand[k, 1]
        ry = cand[k, 2]
        vx = cand[k, 3]
        vy = cand[k, 4]
        wb = cand[k, 6]
        if state == NEW:
            spin, v2, vmax, f2 = _bounds(vx, vy, wa, wb, la, lb, reach)
            thb = cand[k, 5]
            if spin == 0.0 or f2 == 0.0:
                t = _translating_min(pa, pb, rx, ry, vx, vy, ca0, sa0, math.cos(thb),
                                     math.sin(thb), t_max)
                work[k, W_T] = t
                work[k, W_KEY] = t
                work[k, W_STATE] = RESOLVED
                continue
            lo, hi = _window(rx, ry, vx, vy, v2, reach, t_max)
            if lo > hi:
                work[k, W_KEY] = math.inf
                work[k, W_STATE] = OUT
                continue
            min_step = math.sqrt(2.0 * F_TOL * sig_min * sig_min / (2.0 * vmax * vmax + f2))
            cb0 = math.cos(thb)
            sb0 = math.sin(thb)
            work[k, W_HI] = hi
            work[k, W_F2] = f2
            work[k, W_VMAX] = vmax
            work[k, W_MIN_STEP] = min_step
            work[k, W_CB] = cb0
            work[k, W_SB] = sb0
            work[k, W_STATE] = SEARCHING
            t = lo
        else:
            t = work[k, W_T]
            hi = work[k, W_HI]
            f2 = work[k, W_F2]
            vmax = work[k, W_VMAX]
            min_step = work[k, W_MIN_STEP]
            cb0 = work[k, W_CB]
            sb0 = work[k, W_SB]
        floor = max(cand[k, 0], 0.0)
        t, status, n_steps = _advance(pa, pb, rx, ry, vx, vy, ca0, sa0, wa, cb0, sb0, wb, t,
                                      hi, f2, vmax, min_step, floor, k_next)
        work[k, W_STEPS] += n_steps
        work[k, W_T] = t
        if status == TOUCHES:
            return k, t
        if status == LEFT:
            work[k, W_KEY] = math.inf
            work[k, W_STATE] = OUT
        else:  # another row's bound is smaller now: advance that one
            work[k, W_KEY] = max(t, floor)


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


FUSED_KERNELS = ShapeKernels(fused_time_to_contact, fused_contact, fused_gap,
                             fused_earliest_contact)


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

    Parameters
    ----------
    offsets : array_like, shape (k, 2)
        Body-frame centres of the disks measured from the body's reference point,
        which is its position, the point it rotates about, and is taken as its centre
        of mass (D).
    diameters : float or array_like, shape (k,)
        One diameter for every disk, or one each (D). Default 1.
    mass : float
        Mass of the body (m). Default 1.
    moment_of_inertia : float, optional
        About the reference point (m D^2). Default: the uniform lamina, below.

    Raises
    ------
    granflow.ParameterError
        For non-positive diameters or mass, a diameter count that does not match,
        or (without ``moment_of_inertia``) a union whose centroid is not at the
        reference point.

    Notes
    -----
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
            # Green's theorem sums terms of order R^2 per arc: the centroid's round-off
            # grows as eps R (R / r_min), R the bounding radius, r_min the smallest disk.
            scale = max(radius, 1e-300) * max(1.0, radius / float(np.min(0.5 * d)))
            if math.hypot(xc, yc) > 1e-9 * scale:
                raise ParameterError(
                    f"the union of these disks has its centroid at ({xc:.6g}, {yc:.6g}), "
                    "not at the reference point (0, 0): build it with "
                    "FusedDisks.centred(offsets, diameters), which shifts the offsets by "
                    "minus the centroid, or give moment_of_inertia explicitly for a body "
                    "whose centre of mass is not the lamina's centroid")
            inertia = self.mass * jj / area
        else:
            inertia = positive("moment_of_inertia", self.moment_of_inertia)
        object.__setattr__(self, "moment_of_inertia", float(inertia))

    @classmethod
    def centred(cls, offsets, diameters=1.0, mass=1.0):
        """The union of disks at ``offsets`` (any reference point) shifted so that its
        centroid is the body's reference point: a uniform lamina's centre of mass.

        Parameters
        ----------
        offsets : array_like, shape (k, 2)
            Disk centres in any body frame (D).
        diameters : float or array_like, shape (k,)
            One diameter or one per disk (D). Default 1.
        mass : float
            Mass of the body (m). Default 1.

        Returns
        -------
        FusedDisks
            With offsets minus the union's centroid (exact, by Green's theorem on the
            boundary arcs) and the lamina's moment of inertia.
        """
        arr = _as_offsets(offsets)
        d = np.broadcast_to(np.asarray(diameters, dtype=float), (len(arr),))
        _, xc, yc, _ = union_moments(arr, 0.5 * d)
        return cls(offsets=arr - [xc, yc], diameters=diameters, mass=mass)

    @classmethod
    def dumbbell(cls, aspect, diameter=1.0, mass=1.0):
        """The paper's dumbbell: two disks of diameter D whose centres are L = aspect * D
        apart, at body-frame offsets (+-L/2, 0).

        Parameters
        ----------
        aspect : float
            L/D >= 0; aspect = 0 is a disk (of diameter D).
        diameter : float
            D of both disks. Default 1.
        mass : float
            Mass of the body. Default 1.

        Returns
        -------
        FusedDisks
            The dumbbell, with the lamina's moment of inertia
            m (D^2 / 8 + L^2 / 4) for L >= D.
        """
        aspect = finite("aspect", aspect)
        if aspect < 0.0:
            raise ParameterError(
                f"aspect (L/D) must be >= 0, got {aspect!r}; aspect = 0 is a disk, "
                "the paper uses 0 <= L/D <= 1")
        diameter = positive("diameter", diameter)
        half = 0.5 * aspect * diameter
        return cls(offsets=[[-half, 0.0], [half, 0.0]], diameters=diameter, mass=mass)

    @property
    def oriented(self):
        """False for a single disk at the centre of mass (``dumbbell(0)``): its angle is
        not observable and smooth impulses, all through its centre, never change its
        spin."""
        return bool(np.any(np.hypot(self.offsets[:, 0], self.offsets[:, 1]) > 0.0))

    @property
    def aspect(self):
        """L/D for a two-disk body of equal diameters, else nan."""
        if len(self.offsets) == 2 and self.diameters[0] == self.diameters[1]:
            return float(np.hypot(*(self.offsets[1] - self.offsets[0])) / self.diameters[0])
        return math.nan

    def params(self):
        k = len(self.offsets)
        out = np.empty(HEADER + 3 * k + 3)
        out[:HEADER] = (k, self.mass, self.moment_of_inertia, self.bounding_radius)
        out[HEADER:-3] = np.column_stack([self.offsets, self.diameters]).ravel()
        out[-3:] = params_tail(self.offsets, self.diameters)
        return out

    def kernels(self):
        return FUSED_KERNELS

    def to_dict(self):
        return {"type": "FusedDisks", "offsets": self.offsets.tolist(),
                "diameters": self.diameters.tolist(), "mass": self.mass,
                "moment_of_inertia": self.moment_of_inertia}

    def disks(self):
        return np.array(self.offsets), np.array(self.diameters)
