"""The bodies' kinematic state as one 64-byte record per body.

The event loop reads a neighbour's position, velocity, clock, angle and spin together;
in one row [x, y, vx, vy, clock, angle, spin, spare] of a (n, 8) array starting on a
64-byte boundary they are one cache line instead of five. The loop's ``Bodies``
(``loop_state.py``) still hold the arrays ``pos`` (n, 2), ``vel`` (n, 2), ``ang``,
``angv``, ``clock`` (n,): they are views of the record (strided numpy arrays, which
numba compiles like any other). In large systems (``event_records.py``) the spare column
holds the collision counter ``collisions`` (an int64 view), which a prediction reads for
every candidate it keeps: then it comes with the candidate's kinematics (``python -m
granflow.bench.engine.records_cost N disk event``: -8 to -9 % per collision at N = 1e5
and 1e6; with everything in cache the strided counter costs +8 %, so small systems keep
it contiguous).
Measured with ``python -m granflow.bench.engine.records_cost N case`` (CPU us per collision,
smallest of six alternating chunks, separate arrays -> records): elastic periodic
disks N = 1e4 1.11 -> 1.05 and 1.135 -> 1.098, N = 1e6 3.59 -> 3.48; sheared dumbbells
N = 1e4 within the noise (3.71 / 3.54 / 3.30 -> 3.83 / 3.21 / 3.19, three runs).
"""

import numpy as np

RECORD_COLUMNS = 8
ALIGN_BYTES = 64


def aligned_rows(rows, cols):
    """An uninitialised float64 array (rows, cols) whose data starts on a 64-byte
    boundary (numpy only guarantees 16)."""
    per_line = ALIGN_BYTES // 8
    raw = np.empty(rows * cols + per_line)
    start = (-raw.ctypes.data % ALIGN_BYTES) // 8
    return raw[start:start + rows * cols].reshape(rows, cols)


def body_records(pos, vel, ang, angv, clock, collisions=None):
    """(pos, vel, ang, angv, clock) copied into one record per body, as views of it;
    with ``collisions`` (int64 collision counters) also those, in the spare column, as
    a sixth view."""
    n = len(pos)
    rec = aligned_rows(n, RECORD_COLUMNS)
    rec[:, 0:2] = pos
    rec[:, 2:4] = vel
    rec[:, 4] = clock
    rec[:, 5] = ang
    rec[:, 6] = angv
    rec[:, 7] = 0.0
    views = (rec[:, 0:2], rec[:, 2:4], rec[:, 5], rec[:, 6], rec[:, 4])
    if collisions is None:
        return views
    counters = rec.view(np.int64)[:, 7]
    counters[:] = collisions
    return views + (counters,)
