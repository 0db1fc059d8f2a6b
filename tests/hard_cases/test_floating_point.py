"""Floating-point edge cases: huge and tiny speeds, tiny boxes, N = 2 (EventDriven)."""

import numpy as np
import pytest

import granflow as gf
from granflow.testing import find_overlaps

from hard_case_helpers import EPS, energy, run_isolated, scene


@pytest.mark.parametrize("shape", [gf.Disk(), gf.FusedDisks.dumbbell(1.0)],
                         ids=["disk", "dumbbell"])
@pytest.mark.parametrize("speed", [1e-6, 1e6])
def test_speed_scaling(shape, speed):
    """Hard bodies have no intrinsic time scale: velocities x s and time / s give the
    same trajectories. Could go wrong: absolute tolerances (contact, approach, collapse
    thresholds, re-base period) that assume speeds of order 1. The scaled run must
    match the unit run collision for collision (times x s) and keep energy and no
    overlap."""
    sc = scene(shape)
    st = gf.initial_state(sc, 64, 0.4, seed=5)
    st.velocities = np.random.default_rng(6).normal(size=(64, 2))
    st.angular_velocities = np.random.default_rng(7).normal(size=64)
    ref = gf.Simulation(sc, st).advance(1.0)
    fast = st.copy()
    fast.velocities *= speed
    fast.angular_velocities *= speed
    sim = gf.Simulation(sc, fast)
    e0 = energy(sc, sim.state)
    log = sim.advance(1.0 / speed)
    assert len(ref) > 100
    k = min(len(ref), len(log), 100)
    assert np.array_equal(np.minimum(ref.i, ref.j)[:k], np.minimum(log.i, log.j)[:k])
    assert np.allclose(ref.time[:k], log.time[:k] * speed, rtol=0.0, atol=1e-8)
    assert abs(energy(sc, sim.state) - e0) <= 1e-10 * e0
    assert find_overlaps(sc, sim.state) == []


@pytest.mark.parametrize("boundary", [gf.Periodic(), gf.LeesEdwards(1.0)],
                         ids=["periodic", "lees-edwards"])
def test_box_six_bounding_radii(boundary):
    """The smallest box allowed: 6 bounding radii a side (3 interaction ranges, 3 cells
    per side). Could go wrong: a pair re-colliding through another x-image than the one
    nearest when it was predicted (cells choose the image for that), a body meeting
    itself through the sheared boundary,
    double-counted cells. 3 dumbbells, 20000 collisions: no overlap, p_y conserved,
    energy conserved without shear."""
    shape = gf.FusedDisks.dumbbell(1.0)
    sc = scene(shape, 1.0, boundary)
    side = 6.0 * shape.bounding_radius
    st = gf.State([[0.5, 0.5], [2.0, 1.5], [1.0, 2.6]],
                  np.random.default_rng(1).normal(size=(3, 2)), [0.0, 0.0, 0.0],
                  [1.0, -2.0, 0.5], [side, side])
    sim = gf.Simulation(sc, st)
    py0 = sim.state.velocities[:, 1].sum()
    e0 = energy(sc, sim.state)
    # 20000 collisions take t = 399 sheared but t = 29127 without shear (0.7 collisions
    # per time unit): chunks of 0.25 and 10, about 1600 and 2900 overlap checks. The
    # log is not used, but recording runs the loop test_trajectories compiles for
    # elastic sheared dumbbells (record=False compiled one more for this test alone)
    chunk = 0.25 if boundary.sheared else 10.0
    while sim.counters["collisions"] < 20_000:
        sim.advance(chunk)
        assert find_overlaps(sc, sim.state) == []
        # an elastic gas collides at a constant rate; one losing energy would never
        # get there
        assert sim.time <= (1_000.0 if boundary.sheared else 60_000.0), sim.counters
    c = sim.counters["collisions"]
    vmax = float(np.abs(sim.state.velocities).max())
    assert abs(sim.state.velocities[:, 1].sum() - py0) <= 4 * c * EPS * vmax
    if not boundary.sheared:
        assert abs(energy(sc, sim.state) - e0) <= 1e-10 * e0
    with pytest.raises(gf.ParameterError, match="too small"):
        gf.Simulation(sc, gf.State(st.positions * 0.9, st.velocities, st.angles,
                                   st.angular_velocities, [0.9 * side, 0.9 * side]))


def test_two_bodies():
    """N = 2 disks in a periodic box, bouncing forever through the images. Could go
    wrong: a single pair re-predicted against its own last contact (a hang), image
    bookkeeping with one partner, a crossing that ping-pongs at a cell edge (a body
    exactly on the box edge with two cells across once hung the engine). 1e5
    collisions, exact energy, no overlap; in a subprocess with a timeout."""
    out = run_isolated("""
        import time, granflow as gf
        from granflow.testing import find_overlaps
        sc = gf.Scene(gf.Disk(), gf.NormalRestitution(1.0), gf.Periodic())
        st = gf.State([[1.0, 1.0], [2.5, 1.3]], [[1.0, 0.37], [-0.4, 0.1]], [0.0, 0.0],
                      [0.0, 0.0], [3.2, 3.1])
        sim = gf.Simulation(sc, st)
        e0 = sum(sim.state.kinetic_energy(sc.shape))
        while sim.counters["collisions"] < 100_000:
            sim.advance(100.0, record=False)
            # a constant rate (1e5 collisions by t = 237900) unless energy is lost
            assert sim.time <= 500_000.0, sim.counters
        e1 = sum(sim.state.kinetic_energy(sc.shape))
        print("DE", abs(e1 - e0) / e0, "OV", len(find_overlaps(sc, sim.state)))
    """, timeout=120)
    vals = out.split()
    # each elastic collision changes the energy by a few rounding errors; with one pair
    # they need not cancel, so the bound is linear: 1e5 collisions x 4 eps = 9e-11
    assert float(vals[1]) <= 1e5 * 4 * EPS and vals[3] == "0"


def test_spinning_bodies_at_rest_that_never_touch_end_their_search():
    """Two bodies of two small disks (diameter 0.2 at +-1 from the centre) at rest, one
    unit apart, spinning in step: their disks stay at least 1 apart forever, yet each is
    inside the other's reach, and with zero relative velocity the contact search has
    no window end. It must stop at the re-base (every body is re-predicted there), so
    advance returns, with no collision and the angles turned exactly (in a child process
    with a time limit: a regression would hang)."""
    out = run_isolated("""
        import numpy as np, granflow as gf
        shape = gf.FusedDisks([[-1.0, 0.0], [1.0, 0.0]], diameters=0.2)
        scene = gf.Scene(shape, gf.NormalRestitution(1.0), gf.Periodic())
        state = gf.State(np.array([[3.0, 5.0], [4.0, 5.0]]), np.zeros((2, 2)), np.zeros(2),
                         np.ones(2), np.array([10.0, 10.0]))
        sim = gf.Simulation(scene, state)
        sim.advance(500.0, record=False)
        print(sim.counters["collisions"], sim.counters["rebases"], float(sim.state.angles[0]))
    """)
    collisions, rebases, angle = out.split()
    assert int(collisions) == 0
    assert int(rebases) >= 2  # period 100 ranges / (omega R) = 200: searches cut twice
    assert abs(float(angle) - 500.0) < 1e-9

