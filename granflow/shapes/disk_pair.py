"""Compiled geometry of pairs of disks carried by rigid bodies.

The centre of disk p of body a, relative to the centre of disk q of body b, is

    d(t) = r + v t + R(tha + wa t) a - R(thb + wb t) b

(r, v: relative centre of mass position and velocity, a and b: body-frame offsets of
the two disks). They touch when f(t) = |d(t)|^2 - sigma^2 = 0, sigma = (D_p + D_q)/2.
Without rotation f is a quadratic in t (``translating_root`` solves it exactly); the
search for rotating bodies is in ``fused_disks.fused_time_to_contact``.

Tolerances shared by every search: contact is declared at f <= F_TOL sigma^2 (gap
below ~5e-13 sigma), and "approaching" means a normal speed above APPROACH_TOL times
the speed bound, so the engine's own test of the sign of n . g at execution (whose
rounding is far below that) always agrees with the prediction and a contact is never
re-predicted at the same instant. The stable rule (Bannerman et al. 2014): overlapping
and approaching touches now; overlapping and receding is not a contact.
"""

import math

import numba as nb

F_TOL = 1e-12         # contact when f <= F_TOL sigma^2 (gap below ~5e-13 sigma)
APPROACH_TOL = 1e-10  # approaching means n . g < -APPROACH_TOL x (speed bound)


@nb.njit(inline="always")
def rotate(theta, x, y):
    """R(theta) (x, y): counter-clockwise rotation by theta (radians)."""
    c = math.cos(theta)
    s = math.sin(theta)
    return c * x - s * y, s * x + c * y


SERIES_MAX = 0.5  # |x| (radians) up to which ``turned`` sums the Taylor series


@nb.njit(inline="always")
def turned(c0, s0, x):
    """cos and sin of theta0 + x (radians), from c0 = cos theta0 and s0 = sin theta0.

    For |x| <= SERIES_MAX, cos x and sin x are their Taylor series to x^16 and x^15
    (truncation error below 0.5^17 / 17! = 2e-20, under rounding), about three times
    cheaper than two libm calls; beyond, math.cos and math.sin. Then the addition
    formulas cos(theta0 + x) = c0 cos x - s0 sin x, sin(theta0 + x) = s0 cos x + c0 sin x.
    """
    if -SERIES_MAX <= x <= SERIES_MAX:
        x2 = x * x
        sx = x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (
            -1.0 / 5040.0 + x2 * (1.0 / 362880.0 + x2 * (-1.0 / 39916800.0 + x2 * (
                1.0 / 6227020800.0 + x2 * (-1.0 / 1307674368000.0))))))))
        cx = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (
            1.0 / 40320.0 + x2 * (-1.0 / 3628800.0 + x2 * (1.0 / 479001600.0 + x2 * (
                -1.0 / 87178291200.0 + x2 * (1.0 / 20922789888000.0))))))))
    else:
        cx = math.cos(x)
        sx = math.sin(x)
    return c0 * cx - s0 * sx, s0 * cx + c0 * sx


@nb.njit
def translating_root(dx, dy, vx, vy, sig2, t_max):
    """Earliest root in [0, t_max] of |d + v t|^2 = sigma^2 (exact), inf if none.

    Approaching means d . v < -APPROACH_TOL sigma |v| (grazing passes are not contacts).
    """
    b = dx * vx + dy * vy
    if b >= 0.0:
        return math.inf
    v2 = vx * vx + vy * vy
    if b * b <= APPROACH_TOL * APPROACH_TOL * sig2 * v2:
        return math.inf
    c = dx * dx + dy * dy - sig2
    if c < 0.0:
        return 0.0
    if c > -2.0 * b * t_max:  # the root c / (-b + sqrt(disc)) >= c / (-2 b) is too late
        return math.inf
    disc = b * b - v2 * c
    if disc < 0.0:
        return math.inf
    t = c / (-b + math.sqrt(disc))
    return t if t <= t_max else math.inf


@nb.njit(inline="always")
def safe_step(f, fp, f2):
    """Smallest positive root s of f + fp s - f2 s^2 / 2 = 0, for f > 0 and f2 > 0, in
    the form without cancellation for the sign of fp (receding, fp > 0: (fp + root) /
    f2; approaching: 2 f / (root - fp); root = sqrt(fp^2 + 2 f2 f))."""
    root = math.sqrt(fp * fp + 2.0 * f2 * f)
    if fp > 0.0:
        return (fp + root) / f2
    return 2.0 * f / (root - fp)


@nb.njit
def pair_gap(rx, ry, ax, ay, tha, bx, by, thb, sigma):
    """Signed gap |d| - sigma between disk a and disk b (length), and d (2,)."""
    pax, pay = rotate(tha, ax, ay)
    pbx, pby = rotate(thb, bx, by)
    dx = rx + pax - pbx
    dy = ry + pay - pby
    return math.sqrt(dx * dx + dy * dy) - sigma, dx, dy
