"""Dense sheared packings and long elastic runs (EventDriven), budgeted in wall time."""

import time

import numpy as np
import pytest

import granflow as gf
from granflow.testing import find_overlaps

from conftest import EPS, energy, momentum, scene

BUDGET = 45.0  # seconds per test (the suite must stay under ~4 minutes on 2 cores)


@pytest.mark.slow
def test_dense_sheared_dumbbells():
    """Area fraction 0.75 (what initial_state reaches for aligned L/D = 1 dumbbells),
    Lees-Edwards shear, e = 0.6, N = 216, as many collisions as fit in the budget
    (target 1e6). Could go wrong: overlaps building up in the jammed, strongly sheared
    fluid, or a stall (collisions stop advancing time). Plain e = 0.6 collapses here
    (clusters of a dozen bodies, InelasticCollapse at t ~ 9), so the rule is the TC
    model with contact time 1e-6, as the collapse message advises."""
    sc = gf.Scene(gf.FusedDisks.dumbbell(1.0),
                  gf.TCModel(gf.NormalRestitution(0.6), contact_time=1e-6),
                  gf.LeesEdwards(1.0))
    sim = gf.Simulation(sc, gf.initial_state(sc, 216, 0.75, seed=1))
    sim.advance(0.01, record=False)  # compile
    start = time.perf_counter()
    chunks = 0
    while time.perf_counter() - start < BUDGET and sim.counters["collisions"] < 1_000_000:
        t0, c0 = sim.time, sim.counters["collisions"]
        sim.advance(2.0, record=False)
        chunks += 1
        assert sim.time == pytest.approx(t0 + 2.0)  # time advances: no stall
        assert sim.counters["collisions"] > c0
        assert find_overlaps(sc, sim.state) == []
    c = sim.counters["collisions"]
    print(f"dense: {c} collisions in {time.perf_counter() - start:.1f} s")
    assert c > 200_000


@pytest.mark.slow
def test_long_elastic_run():
    """1000 elastic disks (area fraction 0.5, periodic), as many collisions as fit in
    the budget (the engine re-bases time every period and at the end of every
    advance). Could go wrong: rounding growing with the absolute time (lost precision
    in r + v t), or energy drift. Relative energy drift below 1e-9, momentum at
    rounding, no overlap."""
    sc = scene(gf.Disk())
    st = gf.initial_state(sc, 1000, 0.5, seed=2)
    st.velocities = np.random.default_rng(3).normal(size=(1000, 2))
    st.velocities -= st.velocities.mean(axis=0)
    sim = gf.Simulation(sc, st)
    e0 = energy(sc, sim.state)
    p0 = momentum(sc, sim.state)
    sim.advance(0.01, record=False)
    start = time.perf_counter()
    while time.perf_counter() - start < BUDGET:
        sim.advance(20.0, record=False)
    c = sim.counters["collisions"]
    print(f"long: {c} collisions, t = {sim.time:.4g}, rebases {sim.counters['rebases']}")
    st = sim.state
    assert c > 3_000_000
    assert abs(energy(sc, st) - e0) <= 1e-9 * e0
    vmax = float(np.abs(st.velocities).max())
    assert np.all(np.abs(momentum(sc, st) - p0) <= 4.0 * c * EPS * vmax)
    assert find_overlaps(sc, st) == []
