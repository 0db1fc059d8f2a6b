"""Compiled geometry of one pair of disks carried by two rigid bodies.

The centre of disk p of body a, relative to the centre of disk q of body b, is

    d(t) = r + v t + R(tha + wa t) a - R(thb + wb t) b

(r, v: relative centre of mass position and velocity, a and b: body-frame offsets of
the two disks). They touch when f(t) = |d(t)|^2 - sigma^2 = 0, sigma = (D_p + D_q)/2.

``pair_time_to_contact`` finds the earliest root of f on [0, t_max] in two ways:

* no rotation (wa |a| = wb |b| = 0): f is a quadratic in t, solved exactly;
* rotation: a Frenkel-type search (DynamO's offcentre spheres; REFERENCES). Inside the
  window where |r + v t| <= sigma + |a| + |b| (outside it f > 0), with
  |d'| <= V = |v| + |wa||a| + |wb||b|, |d''| <= A = wa^2 |a| + wb^2 |b| and
  |d| <= Dm = sigma + 2(|a| + |b|), we have |f''| <= F2 = 2 (V^2 + Dm A). From a time t
  with f(t) > 0 no root lies before t + s, s the smallest positive root of
  f(t) + f'(t) s - F2 s^2 / 2 = 0; stepping by s therefore never steps over a root, and
  near a simple root the step is a Newton step from above (quadratic convergence). The
  search stops when f <= F_TOL sigma^2 with f' < 0 (contact, gap below ~1e-13 sigma).
  Within that tolerance a grazing pass is stepped over by at least
  sqrt(2 F_TOL sigma^2 / F2), which can leave an overlap no deeper than the tolerance.

The stable rule (Bannerman et al. 2014): a pair overlapping now and approaching
(f < 0, f' < 0) touches at t = 0; overlapping and receding is not a contact, and the
search goes on with steps that keep f above -F_TOL sigma^2, so an overlap that turns
back into an approach is caught. "Approaching" means a normal speed above
APPROACH_TOL times the speed bound: the engine's own test of the sign of n . g at the
contact then always agrees (its rounding is far below that), so a predicted contact is
never re-predicted at the same instant.
"""

import math

import numba as nb

F_TOL = 1e-12         # contact when f <= F_TOL sigma^2 (gap below ~5e-13 sigma)
APPROACH_TOL = 1e-10  # approaching means n . g < -APPROACH_TOL x (speed bound)
MAX_STEPS = 1_000_000


@nb.njit(inline="always")
def rotate(theta, x, y):
    """R(theta) (x, y): counter-clockwise rotation by theta (radians)."""
    c = math.cos(theta)
    s = math.sin(theta)
    return c * x - s * y, s * x + c * y


@nb.njit
def _f_and_slope(t, rx, ry, vx, vy, ax, ay, tha, wa, bx, by, thb, wb, sig2):
    """f(t) = |d|^2 - sigma^2 and f'(t) = 2 d . d' for the moving disk pair."""
    pax, pay = rotate(tha + wa * t, ax, ay)
    pbx, pby = rotate(thb + wb * t, bx, by)
    dx = rx + vx * t + pax - pbx
    dy = ry + vy * t + pay - pby
    # d' = v + wa x (R a) - wb x (R b); (w x p) = (-w p_y, w p_x)
    ddx = vx - wa * pay + wb * pby
    ddy = vy + wa * pax - wb * pbx
    return dx * dx + dy * dy - sig2, 2.0 * (dx * ddx + dy * ddy)


@nb.njit
def _translating_root(dx, dy, vx, vy, sig2, t_max):
    """Earliest root in [0, t_max] of |d + v t|^2 = sigma^2 (exact), inf if none.

    Approaching means d . v < -APPROACH_TOL sigma |v| (grazing passes are not contacts).
    """
    b = dx * vx + dy * vy
    v2 = vx * vx + vy * vy
    if b >= -APPROACH_TOL * math.sqrt(sig2 * v2):
        return math.inf
    c = dx * dx + dy * dy - sig2
    if c < 0.0:
        return 0.0
    disc = b * b - v2 * c
    if disc < 0.0:
        return math.inf
    t = c / (-b + math.sqrt(disc))
    return t if t <= t_max else math.inf


@nb.njit
def pair_time_to_contact(rx, ry, vx, vy, ax, ay, tha, wa, bx, by, thb, wb, sigma, t_max):
    """Earliest t in [0, t_max] at which disk a (body-frame offset (ax, ay) on a body
    at relative position r, velocity v, angle tha, spin wa) touches disk b (offset
    (bx, by), angle thb, spin wb), sigma = sum of radii. inf if none (module docstring).
    """
    sig2 = sigma * sigma
    la = math.sqrt(ax * ax + ay * ay)
    lb = math.sqrt(bx * bx + by * by)
    spin = abs(wa) * la + abs(wb) * lb
    if spin == 0.0:
        pax, pay = rotate(tha, ax, ay)
        pbx, pby = rotate(thb, bx, by)
        return _translating_root(rx + pax - pbx, ry + pay - pby, vx, vy, sig2, t_max)
    # window where the disks can touch at all: |r + v t| <= sigma + la + lb
    reach = sigma + la + lb
    v2 = vx * vx + vy * vy
    rv = rx * vx + ry * vy
    r2 = rx * rx + ry * ry
    lo = 0.0
    hi = t_max
    if v2 > 0.0:
        disc = rv * rv - v2 * (r2 - reach * reach)
        if disc < 0.0:
            return math.inf
        sq = math.sqrt(disc)
        t_in = (-rv - sq) / v2
        t_out = (-rv + sq) / v2
        if t_out < 0.0:
            return math.inf
        if t_in > lo:
            lo = t_in
        if t_out < hi:
            hi = t_out
    elif r2 > reach * reach:
        return math.inf
    if lo > hi:
        return math.inf
    vmax = math.sqrt(v2) + spin
    amax = wa * wa * la + wb * wb * lb
    f2 = 2.0 * (vmax * vmax + (sigma + 2.0 * (la + lb)) * amax)
    f_tol = F_TOL * sig2
    min_step = math.sqrt(2.0 * f_tol / f2)
    approach = -APPROACH_TOL * 2.0 * sigma * vmax
    t = lo
    f, fp = _f_and_slope(t, rx, ry, vx, vy, ax, ay, tha, wa, bx, by, thb, wb, sig2)
    for _ in range(MAX_STEPS):
        if f <= f_tol:
            if fp < approach:
                return t  # touching or overlapping, and approaching
            # grazing or receding: step so that f stays above -f_tol
            step = _safe_step(f + f_tol, fp, f2) if f + f_tol > 0.0 else min_step
            if step < min_step:
                step = min_step
        else:
            step = _safe_step(f, fp, f2)
        t += step
        if t > hi:
            return math.inf
        f, fp = _f_and_slope(t, rx, ry, vx, vy, ax, ay, tha, wa, bx, by, thb, wb, sig2)
    return t  # not reached in practice: MAX_STEPS minimal steps span the window


@nb.njit(inline="always")
def _safe_step(f, fp, f2):
    """Smallest positive root s of f + fp s - f2 s^2 / 2 = 0, for f > 0 (stable form)."""
    return 2.0 * f / (math.sqrt(fp * fp + 2.0 * f2 * f) - fp)


@nb.njit
def pair_gap(rx, ry, ax, ay, tha, bx, by, thb, sigma):
    """Signed gap |d| - sigma between disk a and disk b (length), and d (2,)."""
    pax, pay = rotate(tha, ax, ay)
    pbx, pby = rotate(thb, bx, by)
    dx = rx + pax - pbx
    dy = ry + pay - pby
    return math.sqrt(dx * dx + dy * dy) - sigma, dx, dy
