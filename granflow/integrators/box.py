"""The box the loops run in: its cell ``Geometry`` and states brought into it.

Both integrators use the same ``Geometry`` (``loop_state.py``): the event loop its
cells, the retrospective loop its sides, shear rate, contact range and overlap
tolerance.
"""

import numpy as np

from ..errors import ParameterError
from .loop_state import Geometry

MIN_CELLS = 3  # cells across the box in each direction, at least
OVERLAP_TOL = 1e-9  # relative to the contact range: deeper overlaps are errors


def cell_geometry(shape, boundary, box):
    """The loops' ``Geometry`` of bodies of ``shape`` in ``box`` under ``boundary``.

    contact_range = 2 bounding radii, the largest centre distance at contact; cells
    are at least that wide and tall, and there are at least 3 across (so that a cell's
    image of a partner is unambiguous); overlap_tol = OVERLAP_TOL contact_range.
    Raises ParameterError for a box under 3 ranges a side.
    """
    lx, ly = (float(v) for v in box)
    rng = 2.0 * shape.bounding_radius
    if min(lx, ly) < MIN_CELLS * rng:
        raise ParameterError(
            f"box {lx:.4g} x {ly:.4g} is too small for bodies of bounding radius "
            f"{shape.bounding_radius:.4g}: each side must be at least "
            f"{2 * MIN_CELLS} bounding radii ({MIN_CELLS * rng:.4g}); use more bodies or "
            "a lower area fraction")
    nx = max(MIN_CELLS, int(lx / (rng * (1.0 + 1e-9))))
    ny = max(MIN_CELLS, int(ly / (rng * (1.0 + 1e-9))))
    return Geometry(lx, ly, nx, ny, lx / nx, ly / ny, float(boundary.shear_rate), rng,
                    OVERLAP_TOL * rng)


def prepared_state(scene, state):
    """A validated copy of ``state`` with every body in the box [0, lx) x [0, ly) through
    the boundary's images and the shear offset in [0, lx) (0 without shear)."""
    state = state.copy()
    state.validate()
    boundary = scene.boundary
    state.shear_offset = float(state.shear_offset % state.box[0]) \
        if boundary.sheared else 0.0
    _wrap_into_box(state, boundary)
    return state


def _wrap_into_box(state, boundary):
    """Positions into [0, lx) x [0, ly), applying the boundary's image shifts."""
    lx, ly = state.box
    pos, vel = state.positions, state.velocities
    ky = np.floor(pos[:, 1] / ly)
    pos[:, 1] -= ky * ly
    top = pos[:, 1] >= ly  # rounding can land exactly on the upper side
    pos[top, 1] -= ly
    ky[top] += 1
    pos[pos[:, 1] < 0.0, 1] = 0.0
    pos[:, 0] -= ky * state.shear_offset
    vel[:, 0] -= ky * boundary.shear_rate * ly
    pos[:, 0] -= np.floor(pos[:, 0] / lx) * lx
    pos[pos[:, 0] >= lx, 0] -= lx
    pos[pos[:, 0] < 0.0, 0] = 0.0
