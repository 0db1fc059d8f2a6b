"""CPU time per collision with the engine's per-body records against separate
contiguous arrays: the bodies' kinematics in one 64-byte record each
(``granflow.integrators.body_records``; bodies.pos, vel, ang, angv, clock), or with
``event`` the layout of large systems (from ``PREFETCH_MIN_BODIES`` bodies): the
event entries in one 128-byte record each (``granflow.integrators.event_records``;
calendar.pair_time, ..., bodies.streak) and the collision counters
bodies.collisions in the body records.

    python -m granflow.bench.engine.records_cost [N] [disk|dumbbell] [body|event]

One simulation (elastic periodic disks, or sheared dumbbells L/D 1 at e = 0.8; area
fraction 0.5) after an untimed stretch; then six rounds, each advancing a chunk with
the arrays as separate copies and a chunk with them as records (the engine's arrays
are swapped between chunks; both layouts compiled beforehand; the trajectory is the
same). Chunks are long enough (about 1.7e5 collisions at N = 1e6) that the re-base at
the end of each call, a pass over all bodies, is a small part of them.
"""

import sys

import numpy as np

import granflow as gf
from granflow.bench.speed import cpu_us_per_collision
from granflow.integrators.body_records import body_records
from granflow.integrators.event_records import EVENT_FIELDS, event_records

BODY_FIELDS = ("pos", "vel", "ang", "angv", "clock")
GROUPS = ("bodies", "cells", "calendar")


def fields_of(engine):
    """field -> array of the engine's bodies, cells and calendar."""
    return {f: v for g in GROUPS for f, v in getattr(engine, g)._asdict().items()}


def records_of(engine, which):
    """field -> view of new records holding the engine's current values."""
    now = fields_of(engine)
    kinematics = [now[k] for k in BODY_FIELDS]
    if which == "body":
        return dict(zip(BODY_FIELDS, body_records(*kinematics)))
    views = event_records(len(now["clock"]), **{k: now[k] for k in EVENT_FIELDS})
    views.update(zip(BODY_FIELDS + ("collisions",),
                     body_records(*kinematics, now["collisions"])))
    return views


def use_arrays(engine, arrays):
    """Put ``arrays`` (field -> array) in the engine's groups."""
    for g in GROUPS:
        group = getattr(engine, g)
        setattr(engine, g, group._replace(**{f: arrays[f] for f in group._fields
                                             if f in arrays}))


def main(n=10_000, case="disk", which="body"):
    if case == "disk":
        scene = gf.Scene(gf.Disk(), gf.NormalRestitution(1.0), gf.Periodic())
    else:
        scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                         gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, n, 0.5, seed=1))
    engine = sim.engine
    sim.advance(0.5 if n >= 100_000 else 2.0, record=False)
    fields = BODY_FIELDS if which == "body" else EVENT_FIELDS + BODY_FIELDS + (
        "collisions",)

    def as_records():
        use_arrays(engine, records_of(engine, which))

    def as_arrays():
        now = fields_of(engine)
        use_arrays(engine, {name: np.ascontiguousarray(now[name]) for name in fields})

    dt = 0.05 if n >= 1_000_000 else 2000.0 / n * (1.0 if case == "disk" else 0.5)
    layouts = {"separate arrays": as_arrays, f"{which} records": as_records}
    for use in layouts.values():  # compile both layouts
        use()
        sim.advance(dt / 10, record=False)
    cost = {name: [] for name in layouts}
    for _ in range(6):
        for name, use in layouts.items():
            use()
            cost[name].append(cpu_us_per_collision(sim, dt))
    for name, values in cost.items():
        print(f"{case} N={n} {name}: us per collision min {min(values):.3f}, all "
              + " ".join(f"{v:.2f}" for v in values))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000,
         sys.argv[2] if len(sys.argv) > 2 else "disk",
         sys.argv[3] if len(sys.argv) > 3 else "body")
