"""The paper's retrospective integrator (issue 4): conservation, agreement with the exact
engine, halving, Lees-Edwards, checkpoints and the counts of what it gets wrong."""

import numpy as np
import pytest

import granflow as gf
from granflow.integrators import Retrospective
from granflow.observables import CollisionFrequency, GranularTemperature, collect, observe
from granflow.testing import check_logged_restitution, find_overlaps

EPS = np.finfo(float).eps


def _scene(shape, e=1.0, boundary=None):
    return gf.Scene(shape, gf.NormalRestitution(e), boundary or gf.Periodic())


def _energy(scene, state):
    return sum(state.kinetic_energy(scene.shape))


@pytest.mark.parametrize("shape", [gf.Disk(), gf.FusedDisks.dumbbell(1.0)],
                         ids=["disk", "dumbbell"])
def test_elastic_conservation(shape):
    """Momentum to rounding and, for e = 1, energy to rounding.

    Every executed collision applies +-P to the pair (momentum exact to a few roundings
    per collision) with an elastic impulse (energy exact to a few roundings of the
    pair's energy, <= e0). What the method gets wrong - missed collisions (pairs passing
    through), dropped secondary collisions, overlaps left - exchanges no impulse, so it
    changes trajectories but not the kinetic energy: the energy tolerance is the
    rounding random walk of the exact engine (test_engine), 10 EPS sqrt(collisions) e0,
    not a function of dt. (The engine's own energy_lost is compiled out for e = 1, so
    only the states can tell.) A coarse step (dt = 0.05, several collisions per body
    per step) is used on purpose. (The log is not used; recording runs the elastic
    loops the tests below and test_fast_rotation compile, where record=False compiled
    one more of each shape for this test alone.)
    """
    scene = _scene(shape)
    state = gf.initial_state(scene, 100, 0.4, seed=7)
    if not type(shape).rotating:
        state.velocities[:] = np.random.default_rng(1).normal(size=(100, 2))
    sim = gf.Simulation(scene, state, Retrospective(0.05, adaptive=False))
    e0 = _energy(scene, sim.state)
    p0 = sim.state.velocities.sum(axis=0) * shape.mass
    sim.advance(20.0)
    c = sim.counters
    st = sim.state
    assert c["collisions"] > 2000
    assert c["missed"] + c["dropped"] + c["overlap_steps"] > 0  # it did get things wrong
    assert abs(_energy(scene, st) - e0) <= 10.0 * EPS * np.sqrt(c["collisions"]) * e0
    vmax = float(np.abs(st.velocities).max())
    p1 = st.velocities.sum(axis=0) * shape.mass
    assert np.all(np.abs(p1 - p0) <= 4.0 * c["collisions"] * EPS * vmax * shape.mass)


def test_energy_lost_matches_kinetic_energy_drop():
    scene = _scene(gf.FusedDisks.dumbbell(0.5), 0.8)
    sim = gf.Simulation(scene, gf.initial_state(scene, 100, 0.3, seed=4),
                        Retrospective(0.01))
    e0 = _energy(scene, sim.state)
    log = sim.advance(5.0)
    e1 = _energy(scene, sim.state)
    assert len(log) > 300 and np.all(log.energy_lost >= 0.0)
    tol = 10.0 * EPS * len(log) * 2.0 * e0 / 100 + 10.0 * EPS * e0
    assert abs(log.energy_lost.sum() - (e0 - e1)) <= tol
    assert abs(sim.energy_lost - (e0 - e1)) <= tol
    assert e0 - e1 > 0.05 * e0
    # the restitution law, independently of the engine's energy bookkeeping: every
    # collision lost (1 - e)/(1 + e) J^2 K / 2 of its impulse J, and the states' kinetic
    # energy fell by the sum. Contact speeds: a periodic box only loses energy, so
    # |v| <= sqrt(2 e0 / m), |w| <= sqrt(2 e0 / I), arms <= the bounding radius
    sh = scene.shape
    speed = 2.0 * (np.sqrt(2.0 * e0 / sh.mass)
                   + sh.bounding_radius * np.sqrt(2.0 * e0 / sh.moment_of_inertia))
    law = check_logged_restitution(sh, log, 0.8, speed)
    assert abs(law.sum() - (e0 - e1)) <= tol


def test_small_step_reproduces_event_driven_collisions():
    """With halving, every collision of a step is found at its exact time (the same
    time_to_contact kernel), so over a short run (before chaos amplifies rounding) the
    collision sequence is the exact engine's."""
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.8, gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 216, 0.5, seed=2)
    a = gf.Simulation(scene, state).advance(0.5)
    sim = gf.Simulation(scene, state, Retrospective(0.005))
    b = sim.advance(0.5)
    assert len(a) > 300
    k = min(len(a), len(b), 300)
    # the same pairs (EventDriven names first the body whose event it was)
    assert np.array_equal(np.minimum(a.i, a.j)[:k], np.minimum(b.i, b.j)[:k])
    assert np.array_equal(np.maximum(a.i, a.j)[:k], np.maximum(b.i, b.j)[:k])
    sign = np.where(a.i[:k] == b.i[:k], 1.0, -1.0)[:, None]  # impulse is on i
    assert np.allclose(a.time[:k], b.time[:k], rtol=0.0, atol=1e-9)
    assert np.allclose(a.impulse[:k], sign * b.impulse[:k], rtol=0.0, atol=1e-7)
    assert np.allclose(a.separation[:k], sign * b.separation[:k], rtol=0.0, atol=1e-7)


@pytest.mark.slow
def test_agrees_with_event_driven_on_sheared_dumbbells():
    """nu and T of sheared dumbbells (N = 216, L/D = 1, area fraction 0.5, e = 0.8)
    agree with EventDriven within 4 combined standard errors at a small step."""
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.8, gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 216, 0.5, seed=5)
    results = {}
    for name, integrator in (("ed", None), ("rs", Retrospective(0.01))):
        sim = gf.Simulation(scene, state, integrator)
        obs = observe(sim, [CollisionFrequency(), GranularTemperature()], duration=40.0,
                      every=0.5, equilibrate=10.0)
        res = collect(obs)
        results[name] = (res["collision_frequency"]["nu"], res["temperature"]["T"])
        if integrator is not None:
            c = sim.counters
            assert c["halvings"] > 0 and c["overlap_steps"] == 0
            assert find_overlaps(scene, sim.state) == []
    for a, b in zip(results["ed"], results["rs"]):
        assert abs(a.value - b.value) <= 4.0 * np.hypot(a.error, b.error), (a, b)
        assert abs(a.value - b.value) <= 0.05 * abs(a.value), (a, b)


def test_halving_resolves_a_dense_sheared_case():
    """Area fraction 0.7, L/D = 1, e = 0.6, a step far above the mean free time: the
    first attempts overlap, halving resolves them, and no overlap is ever left."""
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.6, gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, 216, 0.7, seed=3),
                        Retrospective(0.1))
    for _ in range(3):
        sim.advance(0.5, record=False)
        assert find_overlaps(scene, sim.state) == []
    c = sim.counters
    assert c["halvings"] > 100 and c["collisions"] > 3000
    assert c["overlap_steps"] == 0 and c["at_smallest_step"] == 0
    assert c["max_overlap"] == 0.0
    assert sim.engine.dt <= 0.1


def test_fixed_step_counts_overlaps():
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.6, gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, 216, 0.7, seed=3),
                        Retrospective(0.1, adaptive=False))
    sim.advance(1.0, record=False)
    c = sim.counters
    assert c["halvings"] == 0 and c["steps"] == 10
    assert c["overlap_steps"] > 0 and c["overlap_pairs"] > 0 and c["max_overlap"] > 0.0
    assert c["dropped"] > 0


def test_missed_collision_is_counted():
    """Two disks approaching head on at relative speed 20 with dt = 1: they pass through
    each other inside one step and are apart again at its end, so the collision is
    missed - and counted."""
    state = gf.State([[20.0, 5.0], [30.0, 5.0]], [[10.0, 0.0], [-10.0, 0.0]], np.zeros(2),
                     np.zeros(2), [60.0, 60.0])
    scene = _scene(gf.Disk())
    sim = gf.Simulation(scene, state, Retrospective(1.0, adaptive=False))
    log = sim.advance(1.0)
    assert len(log) == 0 and sim.counters["missed"] == 1
    assert sim.counters["audit_clipped"] == 0
    assert np.allclose(sim.state.positions, [[30.0, 5.0], [20.0, 5.0]])
    # a step small enough finds it at its exact time
    sim = gf.Simulation(scene, state, Retrospective(0.1))
    log = sim.advance(1.0)
    assert len(log) == 1 and sim.counters["missed"] == 0
    assert abs(log.time[0] - 0.45) < 1e-12


def test_lees_edwards_wrap_and_offset():
    """Bodies crossing the sheared boundary: p_y conserved, the offset follows
    shear_rate * ly * t, no overlap, positions inside the box."""
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.8, gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 100, 0.4, seed=2)
    sim = gf.Simulation(scene, state, Retrospective(0.01))
    py0 = sim.state.velocities[:, 1].sum()
    sim.advance(5.0, record=False)
    st = sim.state
    c = sim.counters["collisions"]
    assert c > 1000
    vmax = float(np.abs(st.velocities[:, 1]).max())
    assert abs(st.velocities[:, 1].sum() - py0) <= 4.0 * c * EPS * vmax
    lx, ly = st.box
    assert abs(st.shear_offset - (ly * 5.0) % lx) < 1e-9
    assert np.all((st.positions >= 0.0) & (st.positions < st.box))
    assert find_overlaps(scene, st) == []
    ed = gf.Simulation(scene, state)
    ed.advance(5.0, record=False)
    assert abs(ed.state.shear_offset - st.shear_offset) < 1e-9


def test_checkpoint_restart_is_bit_for_bit():
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.8, gf.LeesEdwards(1.0))
    integrator = Retrospective(0.02)
    sim = gf.Simulation(scene, gf.initial_state(scene, 216, 0.5, seed=4), integrator)
    sim.advance(1.3)
    saved = sim.checkpoint()
    first = sim.advance(1.0)
    again = gf.Simulation.from_checkpoint(scene, saved, integrator)
    second = again.advance(1.0)
    assert len(first) > 500
    np.testing.assert_array_equal(first.time, second.time)
    np.testing.assert_array_equal(first.impulse, second.impulse)
    np.testing.assert_array_equal(sim.state.positions, again.state.positions)
    assert sim.counters == again.counters


def test_log_is_physical_and_time_ordered():
    scene = _scene(gf.Disk(), 1.0)
    state = gf.initial_state(scene, 100, 0.3, seed=1)
    state.velocities[:] = np.random.default_rng(2).normal(size=(100, 2))
    sim = gf.Simulation(scene, state, Retrospective(0.02, log_capacity=64))
    log = sim.advance(3.0)  # the small log capacity makes the loop return and resume
    assert len(log) > 200 and sim.time == 3.0
    assert np.all(np.diff(log.time) >= 0.0) and log.time[0] > 0.0 and log.time[-1] <= 3.0
    assert np.allclose(np.hypot(*log.separation.T), 1.0, atol=1e-9)
    assert np.all(np.einsum("ij,ij->i", log.separation, log.impulse) > 0.0)


def test_invalid_parameters_and_initial_overlap():
    with pytest.raises(gf.ParameterError, match="dt"):
        Retrospective(0.0)
    with pytest.raises(gf.ParameterError, match="max_halvings"):
        Retrospective(0.1, max_halvings=-1)
    st = gf.State([[1.0, 1.0], [1.5, 1.0]], np.zeros((2, 2)), np.zeros(2), np.zeros(2),
                  [10.0, 10.0])
    with pytest.raises(gf.OverlapError, match=r"\(0, 1\)"):
        gf.Simulation(_scene(gf.Disk()), st, Retrospective(0.1))
    assert Retrospective(0.1).to_dict()["type"] == "Retrospective"


def test_an_inherited_overlap_does_not_stall_the_halving():
    """Two dumbbells left overlapping by 0.1 D (as a step accepted at the smallest
    step leaves them) and receding at relative speed 1: no shorter step can remove that
    overlap, so it must not halve the step. Halving for it would go down to dt /
    2^max_halvings and stay there until the pair separated: here 0.1 time units in
    steps of 1e-2 / 2^10, 10^4 steps instead of 10; with the default 30 halvings, a
    stall."""
    shape = gf.FusedDisks.dumbbell(1.0)
    scene = _scene(shape)
    state = gf.State(np.array([[5.0, 5.0], [10.0, 5.0]]), np.zeros((2, 2)),
                     np.zeros(2), np.zeros(2), np.array([20.0, 20.0]))
    integrator = Retrospective(0.01, max_halvings=10)
    ck = gf.Simulation(scene, state, integrator).checkpoint()
    ck["pos"][1] = [5.0 + 1.9, 5.0]         # end disks 0.9 apart: overlap 0.1 D
    ck["vel"][:] = [[-0.5, 0.0], [0.5, 0.0]]  # receding
    sim = gf.Simulation.from_checkpoint(scene, ck, integrator)
    assert len(find_overlaps(scene, sim.state)) == 1
    sim.advance(1.0)  # (log unused: the elastic recording loop of the tests above)
    c = sim.counters
    assert c["halvings"] == 0 and c["at_smallest_step"] == 0
    assert c["steps"] == 100 and c["collisions"] == 0
    assert 9 <= c["overlap_steps"] <= 11    # separating takes 0.1 / 1 = 10 steps
    assert not find_overlaps(scene, sim.state)
