"""``find_overlaps``: every overlapping pair of a state, images included."""

import numpy as np

from ..integrators.event_driven import (cell_geometry, cell_table, loop_for,
                                        overlapping_pairs, prepared_state)


def find_overlaps(scene, state, tol=None):
    """Sorted list of (i, j), i < j, of bodies overlapping by more than ``tol`` (length;
    default 1e-9 x the interaction range, 2 bounding radii), through any image.

    Uses the engine's cell lists and the shape's ``gap`` kernel, so it is O(N).
    """
    state = prepared_state(scene, state)
    boundary = scene.boundary
    geo = cell_geometry(scene.shape, boundary, state.box)
    band_x0 = np.zeros(int(geo[3]))
    fs = np.zeros(8)
    fs[1] = state.shear_offset
    loop = loop_for(scene, record=False)
    cell, cmem, ccnt, _ = cell_table(loop, state.positions, geo, band_x0, capacity=1)
    return overlapping_pairs(loop, scene.shape.params(), boundary.params(),
                             state.positions, state.angles, cell, cmem, ccnt, geo, band_x0,
                             fs, tol)
