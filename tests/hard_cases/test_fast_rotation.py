"""Fast rotation: |omega| L / |v| up to 1e3 (EventDriven)."""

import math

import numpy as np
import pytest

import granflow as gf
from granflow.integrators import Retrospective
from granflow.testing import brute_force_time_to_contact, find_overlaps

from hard_case_helpers import energy, scene

SHAPE = gf.FusedDisks.dumbbell(1.0)


@pytest.mark.parametrize("ratio", [10.0, 100.0, 1000.0])
def test_first_contact_matches_brute_force(ratio):
    """A dumbbell spinning at omega = ratio * v / L drifts towards a resting one. Could
    go wrong: the root search steps over a contact that lasts only ~1 / omega (a
    tip sweeping past), i.e. tunnels. The engine's first collision time must equal the
    brute-force first overlap (dense sampling + bisection) to 1e-9, or come earlier
    only where brute force's sampling missed a shorter overlap."""
    v, length = 0.1, 1.0
    omega = ratio * v / length
    a = gf.Body([0.0, 0.0], [v, 0.0], 0.3, omega)
    b = gf.Body([2.6, 0.4], [0.0, 0.0], 1.1, 0.0)
    t_max = 20.0
    t_ref, _ = brute_force_time_to_contact(SHAPE, a, SHAPE, b, t_max, samples=400001)
    t_pred = gf.time_to_contact(SHAPE, a, SHAPE, b, t_max)
    assert math.isfinite(t_ref)
    assert abs(t_pred - t_ref) < 1e-9
    # the whole engine: same first collision, no overlap, energy conserved
    sc = scene(SHAPE)
    st = gf.State([[10.0, 10.0], [12.6, 10.4]], [[v, 0.0], [0.0, 0.0]], [0.3, 1.1],
                  [omega, 0.0], [40.0, 40.0])
    sim = gf.Simulation(sc, st)
    e0 = energy(sc, sim.state)
    log = sim.advance(t_max)
    assert len(log) >= 1 and abs(log.time[0] - t_ref) < 1e-9
    assert abs(energy(sc, sim.state) - e0) <= 1e-12 * e0
    assert find_overlaps(sc, sim.state) == []


def test_fixed_step_would_tunnel():
    """The same approach at ratio 1e3 with a fixed step of 0.02 (the tip moves 1 length
    per 0.01 time): the fixed-step method misses or mis-times the first contact, which
    EventDriven gets right - this is why the exact search matters."""
    v, omega = 0.1, 100.0
    sc = scene(SHAPE)
    st = gf.State([[10.0, 10.0], [12.6, 10.4]], [[v, 0.0], [0.0, 0.0]], [0.3, 1.1],
                  [omega, 0.0], [40.0, 40.0])
    exact = gf.Simulation(sc, st).advance(20.0)
    sim = gf.Simulation(sc, st, Retrospective(0.02, adaptive=False))
    log = sim.advance(20.0)
    wrong = (len(log) == 0 or abs(log.time[0] - exact.time[0]) > 1e-6
             or sim.counters["missed"] > 0)
    assert wrong


def test_spinning_gas_no_overlap():
    """64 dumbbells with |omega| L / |v| ~ 1e3 in a periodic box: could go wrong by
    tunnelling anywhere in the system. After thousands of collisions there is no
    overlap and energy is conserved to rounding."""
    sc = scene(SHAPE)
    st = gf.initial_state(sc, 64, 0.3, seed=3)
    rng = np.random.default_rng(0)
    st.velocities = rng.normal(scale=1e-2, size=(64, 2))
    st.angular_velocities = rng.choice([-1.0, 1.0], 64) * 10.0
    sim = gf.Simulation(sc, st)
    e0 = energy(sc, sim.state)
    for _ in range(4):
        sim.advance(2.0, record=False)
        assert find_overlaps(sc, sim.state) == []
    assert sim.counters["collisions"] > 2000
    assert abs(energy(sc, sim.state) - e0) <= 1e-10 * e0
