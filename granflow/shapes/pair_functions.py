"""Template: one shape type's pair kernels as cached compiled entry points.

``granflow.codegen`` replaces the SPECIALISATION block with the imports of a shape's
kernels; ``granflow.contact`` and ``granflow.initial`` call the functions below, so
Python-level pair queries run the same compiled code as the engine and load from
numba's cache in a new process. Left as it is, this file is the disk variant.
"""

import numba as nb

# --- SPECIALISATION BEGIN ---
from granflow.shapes.disk import disk_time_to_contact as shape_time_to_contact
from granflow.shapes.disk import disk_contact as shape_contact
from granflow.shapes.disk import disk_gap as shape_gap
# --- SPECIALISATION END ---


@nb.njit(cache=True)
def time_to_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, t_max):
    """The shape's time_to_contact kernel (Shape kernel contract)."""
    return shape_time_to_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, t_max)


@nb.njit(cache=True)
def contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb):
    """The shape's contact kernel (Shape kernel contract)."""
    return shape_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb)


@nb.njit(cache=True)
def gap(pa, pb, rx, ry, tha, thb):
    """The shape's gap kernel (Shape kernel contract)."""
    return shape_gap(pa, pb, rx, ry, tha, thb)


@nb.njit(cache=True)
def gaps_to(pa, pb, rx, ry, tha, thb):
    """gap of body a against many bodies b at separations (rx[k], ry[k]), angles thb[k]."""
    out = rx.copy()
    for k in range(len(rx)):
        out[k] = shape_gap(pa, pb, rx[k], ry[k], tha, thb[k])
    return out
