"""Wrapping of cells, bands and separations in a periodic box, shared by the loops.

Plain ``numba.njit`` functions (no ``cache=True``): the loop templates import them and
they are compiled into, and cached with, each generated loop (``granflow.codegen``).
"""

import math

import numba as nb


@nb.njit(inline="always")
def wrap_index(c, nx):
    """c mod nx for the few cells either side of [0, nx) (no division when near)."""
    if c < 0:
        c += nx
        if c < 0:
            c %= nx
    elif c >= nx:
        c -= nx
        if c >= nx:
            c %= nx
    return c


@nb.njit(inline="always")
def nearest_image(dx, lx):
    """dx minus the multiple of lx that brings it into [-lx/2, lx/2]."""
    half = 0.5 * lx
    if dx > half:
        dx -= lx
    elif dx < -half:
        dx += lx
    if dx > half or dx < -half:
        dx -= lx * math.floor(dx / lx + 0.5)
    return dx


@nb.njit(inline="always")
def image_multiple(dx, lx):
    """The multiple of lx nearest to dx, lx round(dx / lx) (by comparisons when
    |dx| < 1.5 lx, else lx floor(dx / lx + 1/2)), so that dx minus it is in [-lx/2, lx/2]."""
    half = 0.5 * lx
    if -half <= dx <= half:
        return 0.0
    if half < dx < 3.0 * half:
        return lx
    if -3.0 * half < dx < -half:
        return -lx
    return lx * math.floor(dx / lx + 0.5)


@nb.njit(inline="always")
def neighbour_band(b, db, ny):
    """Band b + db wrapped into [0, ny), and the image row ky (-1, 0, 1) it is seen
    through from band b."""
    bb = b + db
    if bb < 0:
        return bb + ny, -1
    if bb >= ny:
        return bb - ny, 1
    return bb, 0
