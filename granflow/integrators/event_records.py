"""The bodies' event bookkeeping as one 128-byte record per body (large systems).

An event of body i reads and writes its calendar entries (``pair_time``, ``partner``,
``partner_collisions``, ``partner_image``, ``crossing_time``, ``crossing_side``) and
its cell ``of_body``; a crossing also its column in the cell table ``slot``, a
collision its ``last_collision`` time and ``streak`` (and both bodies' collision
counters, which in these systems live in the body records: ``body_records.py``). As
ten arrays these are up to ten cache lines per body, each a miss once the system is
much larger than the cache; in one record (n, 16), float64 and int64 views of the
same rows starting on a 64-byte boundary, they are two, and the fields every event
reads are in the first:

    columns 0-7: pair_time, crossing_time (float), partner, partner_collisions,
                 partner_image, unused, of_body, crossing_side (int)
    columns 8-15: slot (int), last_collision (float), streak (int), unused

The loop's groups (``loop_state.py``) still hold ten arrays: they are strided views of
the record, like the body records. The engine uses them where it prefetches
(``PREFETCH_MIN_BODIES``): with prefetching, fewer lines to fetch per event pays
(``python -m granflow.bench.engine.records_cost 1000000 disk event``: 2.10-2.16 ->
1.95-2.03 us per collision of periodic disks); with everything in cache the strided
views cost (N = 1e3: 0.81-0.86 -> 0.91-0.95 us). docs/performance.md.
"""

import numpy as np

from .body_records import aligned_rows

EVENT_COLUMNS = 16
FLOAT_FIELDS = {"pair_time": 0, "crossing_time": 1, "last_collision": 9}
INT_FIELDS = {"partner": 2, "partner_collisions": 3, "partner_image": 4, "of_body": 6,
              "crossing_side": 7, "slot": 8, "streak": 10}
EVENT_FIELDS = tuple(FLOAT_FIELDS) + tuple(INT_FIELDS)


def event_records(n, **values):
    """dict field -> view of a new record of n bodies, for every name in
    ``EVENT_FIELDS``; each is copied from ``values`` (an array of n, or a scalar), or
    starts with no event (pair_time, crossing_time inf), no collision (last_collision
    -inf) and 0 elsewhere."""
    unknown = set(values) - set(EVENT_FIELDS)
    if unknown:
        raise KeyError(f"not event record fields: {sorted(unknown)}")
    as_float = aligned_rows(n, EVENT_COLUMNS)
    as_int = as_float.view(np.int64)
    as_int[:] = 0
    views = {name: as_float[:, col] for name, col in FLOAT_FIELDS.items()}
    views.update({name: as_int[:, col] for name, col in INT_FIELDS.items()})
    defaults = {"pair_time": np.inf, "crossing_time": np.inf, "last_collision": -np.inf}
    for name, view in views.items():
        view[:] = values.get(name, defaults.get(name, 0))
    return views
