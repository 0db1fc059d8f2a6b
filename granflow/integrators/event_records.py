"""The bodies' event bookkeeping as one 128-byte record per body (large systems).

An event of body i reads and writes its candidate (time ``ev_t``, partner ``ev_j``, the
partner's counter ``ev_cnt``, image row ``ev_ky``), its crossing (``cr_t``,
``cr_kind``) and cell ``cell``; a crossing also its column in the cell table
``slot``, a collision its last collision time ``lastc`` and ``burst`` count (and both
bodies' counters ``cnt``, which in these systems live in the body records:
``body_records.py``). As ten arrays these are up to ten cache lines per body, each a
miss once the system is much larger than the cache; in one record (n, 16), float64
and int64 views of the same rows starting on a 64-byte boundary, they are two, and the
fields every event reads are in the first:

    columns 0-7: ev_t, cr_t (float), ev_j, ev_cnt, ev_ky, unused, cell, cr_kind (int)
    columns 8-15: slot (int), lastc (float), burst (int), unused

The loop still takes the ten arrays: they are strided views of the record, like the
body records. The engine uses them where it prefetches (``PREFETCH_MIN_BODIES``): with
prefetching, fewer lines to fetch per event pays (``python -m granflow.bench.engine.records_cost
1000000 disk event``, with the counter still in this record: 2.10-2.16 -> 1.95-2.03 us
per collision of periodic disks); with everything in cache the strided views cost
(N = 1e3: 0.81-0.86 -> 0.91-0.95 us). docs/performance.md, session 6.
"""

import numpy as np

from .body_records import aligned_rows

EVENT_COLUMNS = 16
FLOAT_FIELDS = {"ev_t": 0, "cr_t": 1, "lastc": 9}
INT_FIELDS = {"ev_j": 2, "ev_cnt": 3, "ev_ky": 4, "cell": 6, "cr_kind": 7, "slot": 8,
              "burst": 10}
EVENT_FIELDS = tuple(FLOAT_FIELDS) + tuple(INT_FIELDS)


def event_records(n, **values):
    """dict field -> view of a new record of n bodies, for every name in
    ``EVENT_FIELDS``; each is copied from ``values`` (an array of n, or a scalar), or
    starts with no event (ev_t, cr_t inf), no collision (lastc -inf) and 0 elsewhere."""
    unknown = set(values) - set(EVENT_FIELDS)
    if unknown:
        raise KeyError(f"not event record fields: {sorted(unknown)}")
    as_float = aligned_rows(n, EVENT_COLUMNS)
    as_int = as_float.view(np.int64)
    as_int[:] = 0
    views = {name: as_float[:, col] for name, col in FLOAT_FIELDS.items()}
    views.update({name: as_int[:, col] for name, col in INT_FIELDS.items()})
    defaults = {"ev_t": np.inf, "cr_t": np.inf, "lastc": -np.inf}
    for name, view in views.items():
        view[:] = values.get(name, defaults.get(name, 0))
    return views
