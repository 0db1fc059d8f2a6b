"""Dense sheared packings and long elastic runs (EventDriven), budgeted in collisions,
not in wall time (the machine is shared and noisy; each takes a few seconds once
compiled)."""

import numpy as np
import pytest

import granflow as gf
from granflow.testing import find_overlaps

from hard_case_helpers import EPS, energy, momentum, scene

# Events (collisions, cell crossings, stale candidates re-predicted) per collision over
# a chunk: 1.03-1.14 in the dense sheared fluid, up to 1.66 for the elastic disks (a
# crossing every other collision). A loop crawling through crossings or re-predictions
# without colliding would exceed it.
EVENTS_PER_COLLISION = 3.0


@pytest.mark.slow
def test_dense_sheared_dumbbells():
    """Area fraction 0.75 (what initial_state reaches for aligned L/D = 1 dumbbells),
    Lees-Edwards shear, e = 0.6, N = 216, 1e6 collisions. Could go wrong: overlaps building up in the jammed, strongly sheared
    fluid, or a stall (collisions stop advancing time). Plain e = 0.6 collapses here
    (clusters of a dozen bodies, InelasticCollapse at t ~ 9), so the rule is the TC
    model with contact time 1e-6, as the collapse message advises.

    In chunks of 2 time units: a stall shows as a chunk that does not advance time or
    collisions (about 8e4 per chunk here), or as a flood of events per collision."""
    target = 1_000_000
    sc = gf.Scene(gf.FusedDisks.dumbbell(1.0),
                  gf.TCModel(gf.NormalRestitution(0.6), contact_time=1e-6),
                  gf.LeesEdwards(1.0))
    sim = gf.Simulation(sc, gf.initial_state(sc, 216, 0.75, seed=1))
    chunks = 0
    while sim.counters["collisions"] < target:
        t0, c0, ev0 = sim.time, sim.counters["collisions"], sim.counters["events"]
        sim.advance(2.0, record=False)
        chunks += 1
        assert sim.time == pytest.approx(t0 + 2.0)  # time advances: no stall
        dc = sim.counters["collisions"] - c0
        assert dc > 10_000
        assert sim.counters["events"] - ev0 <= EVENTS_PER_COLLISION * dc
        assert find_overlaps(sc, sim.state) == []
        assert chunks <= 100, f"{sim.counters} after {chunks} chunks"
    assert sim.counters["grazing"] == 0  # execution agreed with every prediction


@pytest.mark.slow
def test_long_elastic_run():
    """1000 elastic disks (area fraction 0.5, periodic), 5e6 collisions over t ~ 1500
    (the engine re-bases time every period and at the end of every advance). Could go
    wrong: rounding growing with the absolute time (lost precision in r + v t), or
    energy drift. Relative energy drift below 1e-9 (the rounding random walk is
    ~10 EPS sqrt(5e6) = 5e-12), momentum at rounding, no overlap; chunks of 20 time
    units each with ~7e4 collisions and a bounded number of events per collision."""
    sc = scene(gf.Disk())
    st = gf.initial_state(sc, 1000, 0.5, seed=2)
    st.velocities = np.random.default_rng(3).normal(size=(1000, 2))
    st.velocities -= st.velocities.mean(axis=0)
    sim = gf.Simulation(sc, st)
    e0 = energy(sc, sim.state)
    p0 = momentum(sc, sim.state)
    target = 5_000_000
    while sim.counters["collisions"] < target:
        t0, c0, ev0 = sim.time, sim.counters["collisions"], sim.counters["events"]
        sim.advance(20.0, record=False)
        dc = sim.counters["collisions"] - c0
        assert sim.time == t0 + 20.0 and dc > 10_000
        assert sim.counters["events"] - ev0 <= EVENTS_PER_COLLISION * dc
        assert sim.time <= 3000.0, sim.counters  # ~3.4e3 collisions per time unit
    c = sim.counters["collisions"]
    st = sim.state
    assert abs(energy(sc, st) - e0) <= 1e-9 * e0
    vmax = float(np.abs(st.velocities).max())
    assert np.all(np.abs(momentum(sc, st) - p0) <= 4.0 * c * EPS * vmax)
    assert find_overlaps(sc, st) == []
