"""Exact area, centroid and second moment of a union of disks (a lamina).

The boundary of a union of disks is a set of circular arcs. By Green's theorem,
for a region Omega with counter-clockwise boundary,

    A       = 1/2 \\oint (x dy - y dx)
    A x_c   = 1/2 \\oint x^2 dy,           A y_c = -1/2 \\oint y^2 dx
    J       = \\iint (x^2 + y^2) dA = 1/3 \\oint (x^3 dy - y^3 dx)

and on an arc x = cx + r cos t, y = cy + r sin t every integrand is a polynomial in
cos t and sin t of degree <= 4, integrated here in closed form. An arc of circle k is
part of the boundary where no other disk covers it. The result is exact up to rounding
(no quadrature, no sampling), for any number of disks and any overlaps.
"""

import math

import numpy as np

# centre distances below this times the sum of the radii count as concentric (two disks
# a few ulps apart were counted twice: FusedDisks.dumbbell(1e-17) had twice a disk's area)
CONCENTRIC_TOL = 1e-12


def _cos_powers(t0, t1):
    """Integrals of cos^k t over [t0, t1] for k = 1..4."""
    s0, s1 = math.sin(t0), math.sin(t1)
    c1 = s1 - s0
    c2 = (t1 - t0) / 2 + (math.sin(2 * t1) - math.sin(2 * t0)) / 4
    c3 = (s1 - s1**3 / 3) - (s0 - s0**3 / 3)
    c4 = 3 * (t1 - t0) / 8 + (math.sin(2 * t1) - math.sin(2 * t0)) / 4 + (
        math.sin(4 * t1) - math.sin(4 * t0)) / 32
    return c1, c2, c3, c4


def _sin_powers(t0, t1):
    """Integrals of sin^k t over [t0, t1] for k = 1..4."""
    k0, k1 = math.cos(t0), math.cos(t1)
    s1 = -(k1 - k0)
    s2 = (t1 - t0) / 2 - (math.sin(2 * t1) - math.sin(2 * t0)) / 4
    s3 = (-k1 + k1**3 / 3) - (-k0 + k0**3 / 3)
    s4 = 3 * (t1 - t0) / 8 - (math.sin(2 * t1) - math.sin(2 * t0)) / 4 + (
        math.sin(4 * t1) - math.sin(4 * t0)) / 32
    return s1, s2, s3, s4


def _arc_moments(cx, cy, r, t0, t1):
    """Contributions of the ccw arc [t0, t1] of circle (cx, cy, r) to (A, Ax, Ay, J)."""
    c1, c2, c3, c4 = _cos_powers(t0, t1)
    s1, s2, s3, s4 = _sin_powers(t0, t1)
    area = 0.5 * (r * cx * c1 + r * cy * s1 + r * r * (t1 - t0))
    ax = 0.5 * r * (cx * cx * c1 + 2 * cx * r * c2 + r * r * c3)
    ay = 0.5 * r * (cy * cy * s1 + 2 * cy * r * s2 + r * r * s3)
    jx = cx**3 * c1 + 3 * cx * cx * r * c2 + 3 * cx * r * r * c3 + r**3 * c4
    jy = cy**3 * s1 + 3 * cy * cy * r * s2 + 3 * cy * r * r * s3 + r**3 * s4
    return area, ax, ay, r * (jx + jy) / 3


def _uncovered_arcs(k, centres, radii):
    """Angular intervals of circle k not inside any other disk (ccw, in [0, 2 pi))."""
    cx, cy = centres[k]
    r = radii[k]
    cuts = [0.0, 2 * math.pi]
    inside = {k}  # disks within k (up to rounding): they cover none of its boundary
    for m in range(len(radii)):
        if m == k:
            continue
        dx, dy = centres[m, 0] - cx, centres[m, 1] - cy
        dist = math.hypot(dx, dy)
        rm = radii[m]
        if dist <= CONCENTRIC_TOL * (r + rm):
            # concentric up to rounding: the coverage test below cannot tell the two
            # boundaries apart, so decide here (relative error of the area <~ 1e-12)
            if rm > r or (rm == r and m < k):
                return []  # inside the other disk, or a duplicate: keep the first copy
            inside.add(m)
            continue
        if dist >= r + rm or dist <= abs(r - rm):
            continue
        base = math.atan2(dy, dx)
        # law of cosines, with r^2 - rm^2 factored: r^2 + dist^2 - rm^2 loses dist^2
        # below r^2's last digit (disks 1e-9 apart got half their extra area)
        cos_half = ((r - rm) * (r + rm) + dist * dist) / (2 * r * dist)
        half = math.acos(min(1.0, max(-1.0, cos_half)))  # rounding can leave [-1, 1]
        cuts += [(base - half) % (2 * math.pi), (base + half) % (2 * math.pi)]
    cuts.sort()
    arcs = []
    for t0, t1 in zip(cuts[:-1], cuts[1:]):
        if t1 - t0 <= 0.0:
            continue
        tm = 0.5 * (t0 + t1)
        px, py = cx + r * math.cos(tm), cy + r * math.sin(tm)
        covered = False
        for m in range(len(radii)):
            if m in inside:
                continue
            if math.hypot(px - centres[m, 0], py - centres[m, 1]) < radii[m]:
                covered = True
                break
        if not covered:
            arcs.append((t0, t1))
    return arcs


def union_moments(centres, radii):
    """Area A, centroid (x_c, y_c) and second moment J = iint (x^2 + y^2) dA about the
    origin of the union of disks with the given centres (k, 2) and radii (k,).

    Units: lengths as given; A in length^2, J in length^4. Returns (A, xc, yc, J).
    """
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    area = ax = ay = jj = 0.0
    for k in range(len(radii)):
        for t0, t1 in _uncovered_arcs(k, centres, radii):
            a, x, y, j = _arc_moments(centres[k, 0], centres[k, 1], radii[k], t0, t1)
            area += a
            ax += x
            ay += y
            jj += j
    return area, ax / area, ay / area, jj
