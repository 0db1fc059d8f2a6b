"""The event-driven engine on whole systems (requirement 3 a-c, e, f, h)."""


import numpy as np
import pytest

import granflow as gf
from granflow.testing import check_logged_restitution, find_overlaps

EPS = np.finfo(float).eps


def _scene(shape, e=1.0, boundary=None):
    return gf.Scene(shape, gf.NormalRestitution(e), boundary or gf.Periodic())


def _energy(scene, state):
    return sum(state.kinetic_energy(scene.shape))


def _speed_bound(scene, energy):
    """Bound on any contact velocity |g| = |v_i + w_i x ca - v_j - w_j x cb| while the
    kinetic energy stays below ``energy`` (a periodic box: collisions only lose it):
    each |v| <= sqrt(2 E / m), each |w| <= sqrt(2 E / I), arms <= the bounding radius."""
    sh = scene.shape
    return 2.0 * (np.sqrt(2.0 * energy / sh.mass)
                  + sh.bounding_radius * np.sqrt(2.0 * energy / sh.moment_of_inertia))


def test_sheared_dense_dumbbells_never_overlap():
    """(a) 216 dumbbells L/D = 1 at area fraction 0.7, e = 0.6, Lees-Edwards rate 1."""
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.6, gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, 216, 0.7, seed=3))
    for _ in range(4):
        sim.advance(0.75, record=False)
        # default tolerance 1e-9 x range: the engine's contacts are within ~5e-13
        assert find_overlaps(scene, sim.state) == []
    assert sim.counters["collisions"] > 10_000


def _run_collisions(sim, target, chunk, max_chunks):
    """Advance in chunks until ``target`` collisions, at most ``max_chunks`` (an elastic
    gas collides at a constant rate; one that loses energy collides ever more slowly
    and would never get there)."""
    for _ in range(max_chunks):
        if sim.counters["collisions"] >= target:
            return
        sim.advance(chunk, record=False)
    assert sim.counters["collisions"] >= target, \
        f"{sim.counters['collisions']} collisions after {max_chunks} chunks of {chunk}"


def _check_elastic_energy_and_momentum(shape, n, phi, target, chunk, max_chunks):
    scene = _scene(shape)
    state = gf.initial_state(scene, n, phi, seed=7)
    sim = gf.Simulation(scene, state)
    e0 = _energy(scene, sim.state)
    p0 = sim.state.velocities.sum(axis=0) * shape.mass
    _run_collisions(sim, target, chunk, max_chunks)
    c = sim.counters["collisions"]
    st = sim.state
    # (b) each elastic collision changes the pair's energy by a few roundings of its
    # size (~2 E / n); they add as a random walk, so after c collisions the relative
    # drift is ~ 10 EPS sqrt(c) / n << 1e-10 (1e-10 is the requirement)
    assert abs(_energy(scene, st) - e0) <= 1e-10 * e0
    # (c) v_i += P/m, v_j -= P/m: each collision leaves at most 2 roundings of
    # ~EPS |v|max per component in the total; worst case linear in c
    vmax = float(np.abs(st.velocities).max())
    p1 = st.velocities.sum(axis=0) * shape.mass
    assert np.all(np.abs(p1 - p0) <= 4.0 * c * EPS * vmax * shape.mass + 1e-300)
    return c


# chunks needed: 25 (disks), 21 (dumbbells L/D = 1), 13 (L/D = 0.5); twice that allowed


def test_elastic_disks_conserve_energy_and_momentum_1e6_collisions():
    c = _check_elastic_energy_and_momentum(gf.Disk(), 100, 0.4, 1_000_000, 200.0, 50)
    assert c >= 1_000_000


@pytest.mark.slow
def test_elastic_dumbbells_conserve_energy_and_momentum_1e6_collisions():
    c = _check_elastic_energy_and_momentum(gf.FusedDisks.dumbbell(1.0), 100, 0.4,
                                           1_000_000, 200.0, 42)
    assert c >= 1_000_000


def test_elastic_dumbbells_conserve_energy_short():
    _check_elastic_energy_and_momentum(gf.FusedDisks.dumbbell(0.5), 64, 0.5, 50_000, 20.0,
                                       26)


def test_lees_edwards_conserves_y_momentum():
    """(c) under shear only v_x jumps at the y boundary: total p_y is conserved."""
    scene = _scene(gf.FusedDisks.dumbbell(1.0), 0.8, gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, 100, 0.4, seed=2))
    py0 = sim.state.velocities[:, 1].sum()
    sim.advance(5.0, record=False)
    c = sim.counters["collisions"]
    vmax = float(np.abs(sim.state.velocities[:, 1]).max())
    assert c > 1000
    assert abs(sim.state.velocities[:, 1].sum() - py0) <= 4.0 * c * EPS * vmax


@pytest.mark.parametrize("shape", [gf.Disk(), gf.FusedDisks.dumbbell(1.0)],
                         ids=["disk", "dumbbell"])
def test_overlapping_approaching_pair_collides_at_once(shape):
    """The stable rule (Bannerman et al. 2014): bodies left overlapping by a rounding-
    sized 1e-10 D (below the engine's overlap tolerance, 1e-9 of the range) and
    approaching collide at once, dt = 0. Head-on (dumbbells tip to tip, not spinning),
    equal masses, e = 1: by hand the velocities are exchanged at t = 0 and the bodies
    part. Without the rule they would pass through each other."""
    reach = 1.0 + (1.0 if type(shape).rotating else 0.0)  # centre distance at contact
    d = reach - 1e-10
    state = gf.State([[5.0, 10.0], [5.0 + d, 10.0]], [[1.0, 0.0], [-1.0, 0.0]],
                     np.zeros(2), np.zeros(2), [20.0, 20.0])
    scene = _scene(shape)
    sim = gf.Simulation(scene, state)
    log = sim.advance(1.0)
    assert len(log) == 1 and log.time[0] == 0.0
    np.testing.assert_allclose(sim.state.velocities, [[-1.0, 0.0], [1.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(sim.state.positions[:, 0], [4.0, 6.0 + d], atol=1e-12)
    assert find_overlaps(scene, sim.state) == []


@pytest.mark.parametrize("integrator", ["event_driven", "retrospective"])
@pytest.mark.parametrize("velocity, crossings", [((0.3, 2.3), 2), ((-0.2, -1.7), -2)],
                         ids=["up", "down"])
def test_lees_edwards_boundary_crossings_by_hand(integrator, velocity, crossings):
    """A body that crosses the sheared boundary k times (k > 0 up, k < 0 down) follows
    the Lees-Edwards rule - through the top it re-enters at the bottom with x -= the
    offset at that instant and v_x -= shear_rate ly - which sums, whatever the crossing
    times, to y = y0 + vy t - k ly, v_x = vx - k shear_rate ly and
    x = x0 + vx t - k (offset0 + shear_rate ly t) (mod lx), k = floor((y0 + vy t) / ly);
    the offset is offset0 + shear_rate ly t (mod lx). Computed here by hand; a wrong
    velocity jump, offset or sign is an error of order one. Two disks lx / 2 apart in
    x moving alike (so they never meet: the log stays empty, and the restitution plays
    no part; e = 0.8 runs the sheared inelastic disk loops test_trajectories compiles,
    where e = 1 compiled two Retrospective loops for this test alone). Tolerance:
    positions of size ~100 after ~10 roundings each (~1000 steps for Retrospective):
    1e-11."""
    from granflow.integrators import Retrospective
    rate, lx, ly, offset0, duration = 0.7, 12.0, 10.0, 3.25, 9.0
    scene = _scene(gf.Disk(), 0.8, gf.LeesEdwards(rate))
    pos = np.array([[2.0, 2.0], [8.0, 2.0]])
    vel = np.array([velocity, velocity])
    state = gf.State(pos, vel, np.zeros(2), np.zeros(2), [lx, ly], shear_offset=offset0)
    sim = gf.Simulation(scene, state,
                        Retrospective(0.01) if integrator == "retrospective" else None)
    log = sim.advance(duration)
    assert len(log) == 0
    st = sim.state
    k = np.floor((pos[:, 1] + vel[:, 1] * duration) / ly)
    assert k.tolist() == [crossings, crossings]
    y = pos[:, 1] + vel[:, 1] * duration - k * ly
    vx = vel[:, 0] - k * rate * ly
    x = np.mod(pos[:, 0] + vel[:, 0] * duration - k * (offset0 + rate * ly * duration), lx)
    np.testing.assert_allclose(st.velocities[:, 0], vx, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(st.velocities[:, 1], vel[:, 1])
    np.testing.assert_allclose(st.positions[:, 1], y, rtol=0, atol=1e-11)
    dx = np.mod(st.positions[:, 0] - x + lx / 2, lx) - lx / 2  # periodic in x
    np.testing.assert_allclose(dx, 0.0, rtol=0, atol=1e-11)
    # (Retrospective adds the offset step by step: 900 roundings of ~1e-15)
    assert st.shear_offset == pytest.approx((offset0 + rate * ly * duration) % lx, abs=1e-11)


@pytest.mark.parametrize("shape", [gf.Disk(), gf.FusedDisks.dumbbell(1.0)],
                         ids=["disk", "dumbbell"])
def test_energy_lost_log_matches_kinetic_energy_drop(shape):
    """(f) sum of CollisionLog.energy_lost == drop of kinetic energy (inelastic)."""
    scene = _scene(shape, 0.8)
    sim = gf.Simulation(scene, gf.initial_state(scene, 100, 0.3, seed=4))
    e0 = _energy(scene, sim.state)
    log = sim.advance(12.0)
    e1 = _energy(scene, sim.state)
    assert len(log) > 300 and np.all(log.energy_lost >= 0.0)
    # each collision's energy (~ 2 e0 / n) is rounded a few times both in the record and
    # in the velocities: 10 EPS x (2 e0 / n) per collision, linear worst case
    tol = 10.0 * EPS * len(log) * 2.0 * e0 / 100 + 10.0 * EPS * e0
    assert abs(log.energy_lost.sum() - (e0 - e1)) <= tol
    assert abs(sim.energy_lost - (e0 - e1)) <= tol
    assert e0 - e1 > 0.05 * e0  # the run really dissipated
    # the two sums above are outputs of the same impulses; the restitution law ties
    # them to e: every collision lost (1 - e)/(1 + e) J^2 K / 2 of its impulse J
    # (granflow.testing.check_logged_restitution, rounding tolerance there), and the
    # kinetic energy of the states fell by the sum of those
    law = check_logged_restitution(shape, log, 0.8, _speed_bound(scene, e0))
    assert abs(law.sum() - (e0 - e1)) <= tol


def test_log_is_physical():
    scene = _scene(gf.Disk(), 1.0)
    sim = gf.Simulation(scene, gf.initial_state(scene, 100, 0.3, seed=1))
    e0 = _energy(scene, sim.state)
    log = sim.advance(2.0)
    assert len(log) > 100
    assert np.all(np.diff(log.time) >= 0.0) and log.time[0] > 0.0 and log.time[-1] <= 2.0
    # disks touch at centre distance D (the kernel's contact tolerance is ~1e-12)
    assert np.allclose(np.hypot(*log.separation.T), 1.0, atol=1e-9)
    # repulsive impulses along the separation
    assert np.all(np.einsum("ij,ij->i", log.separation, log.impulse) > 0.0)
    cross = log.separation[:, 0] * log.impulse[:, 1] - log.separation[:, 1] * log.impulse[:, 0]
    assert np.all(np.abs(cross) <= 1e-12 * np.hypot(*log.impulse.T))
    # elastic: the kinetic energy of the states is unchanged (the log's energy_lost is
    # compiled out for e = 1, so it could not tell). Each collision rounds the pair's
    # energy (<= e0) a few times, as a random walk over the collisions: 10 EPS sqrt(c)
    # e0; an inelastic kernel loses a fraction of order 1 - e^2 per collision
    assert abs(_energy(scene, sim.state) - e0) <= 10.0 * EPS * np.sqrt(len(log)) * e0


def test_aspect_zero_dumbbell_follows_disk_trajectory():
    """(e) aspect 0: both disks of the dumbbell coincide, the kernels reduce to the disk's
    (rotations of the zero offset vanish exactly), so trajectories agree to rounding.

    Torques ca x P are rounding-level (~1e-17) for central contacts; hard disks amplify
    perturbations by ~e per collision, so after ~2 collisions per body a 1e-17 seed
    stays below 1e-9 (the tolerance)."""
    disk_scene = _scene(gf.Disk())
    db_scene = _scene(gf.FusedDisks.dumbbell(0.0))
    state = gf.initial_state(disk_scene, 64, 0.3, seed=9)
    a = gf.Simulation(disk_scene, state)
    b = gf.Simulation(db_scene, state)
    la, lb = a.advance(1.5), b.advance(1.5)
    assert len(la) > 50
    assert len(la) == len(lb)
    assert np.array_equal(la.i, lb.i) and np.array_equal(la.j, lb.j)
    assert np.allclose(la.time, lb.time, rtol=0.0, atol=1e-9)
    sa, sb = a.state, b.state
    assert np.allclose(sa.positions, sb.positions, rtol=0.0, atol=1e-9)
    assert np.allclose(sa.velocities, sb.velocities, rtol=0.0, atol=1e-9)


def test_advance_is_exact_in_time_and_record_false_returns_none():
    """(h)"""
    scene = _scene(gf.Disk(), 0.9)
    sim = gf.Simulation(scene, gf.initial_state(scene, 50, 0.3, seed=1))
    assert sim.advance(0.3, record=False) is None
    log = sim.advance(0.7)
    assert isinstance(log, gf.CollisionLog)
    assert np.all((log.time > 0.3) & (log.time <= 1.0))
    assert sim.time == 0.3 + 0.7 and sim.state.time == 0.3 + 0.7
    assert len(sim.advance(0.0)) == 0 and sim.time == 1.0
    t = sim.time
    for d in (1e-3, 0.25, 2.0):
        sim.advance(d, record=False)
        t += d
        assert sim.time == t
    with pytest.raises(gf.ParameterError):
        sim.advance(-1.0)


def test_free_flight_positions_exact():
    """Two disks that never meet: after advance(d) every position is x0 + v d (mod box)."""
    pos = [[1.0, 1.0], [5.0, 5.0]]
    vel = [[0.3, 0.0], [-0.3, 0.0]]
    state = gf.State(pos, vel, np.zeros(2), np.zeros(2), [10.0, 10.0])
    sim = gf.Simulation(_scene(gf.Disk()), state)
    log = sim.advance(25.0)
    assert len(log) == 0
    expect = (np.array(pos) + 25.0 * np.array(vel)) % 10.0
    assert np.allclose(sim.state.positions, expect, rtol=0.0, atol=1e-12)


def test_checkpoint_restart_is_bit_for_bit():
    # restoring the calendar, cells and clocks (not re-predicting) makes the continuation
    # identical to the last bit: any difference would show in the collision times
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, 216, 0.5, seed=4))
    sim.advance(2.3)
    saved = sim.checkpoint()
    first = sim.advance(3.0)
    again = gf.Simulation.from_checkpoint(scene, saved)
    second = again.advance(3.0)
    assert len(first) > 1000
    np.testing.assert_array_equal(first.time, second.time)
    np.testing.assert_array_equal(first.impulse, second.impulse)
    np.testing.assert_array_equal(sim.state.positions, again.state.positions)


def test_large_systems_keep_event_records_across_checkpoints():
    """From PREFETCH_MIN_BODIES bodies the event entries are views of one record per body
    (event_records.py) and the collision counters live in the body records, in a new
    engine and in one restored from a checkpoint, which then continues bit for bit."""
    from granflow.integrators.event_driven import PREFETCH_MIN_BODIES
    scene = _scene(gf.Disk(), 0.8, gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, PREFETCH_MIN_BODIES, 0.5, seed=2))
    sim.advance(0.5)
    again = gf.Simulation.from_checkpoint(scene, sim.checkpoint())
    for engine in (sim.engine, again.engine):
        # one block of memory
        assert np.may_share_memory(engine.calendar.pair_time, engine.bodies.streak)
        assert np.may_share_memory(engine.bodies.collisions, engine.bodies.pos)
    first, second = sim.advance(0.1), again.advance(0.1)
    assert len(first) > PREFETCH_MIN_BODIES / 10
    np.testing.assert_array_equal(first.time, second.time)
    np.testing.assert_array_equal(first.impulse, second.impulse)


def test_checkpoint_from_another_scene_is_refused():
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, 216, 0.5, seed=4))
    other = gf.Scene(gf.FusedDisks.dumbbell(0.5), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    with pytest.raises(gf.ParameterError, match="another scene"):
        gf.Simulation.from_checkpoint(other, sim.checkpoint())


def test_cells_hold_a_near_close_packed_crystal():
    """A cell's member table has room for every body that fits in it without overlap
    (area bound); a hexagonal crystal of disks at 98 % of close packing (area fraction
    0.87) is the densest state a cell can meet: it runs, stays overlap-free and
    conserves energy."""
    from granflow.integrators.event_driven import cell_capacity
    rows, cols, a = 16, 16, 1.0 / 0.99  # neighbour distance a: gaps of 1 %
    pos = np.array([[(c + 0.5 * (r % 2)) * a, r * a * np.sqrt(3) / 2]
                    for r in range(rows) for c in range(cols)]) + 0.1
    box = np.array([cols * a, rows * a * np.sqrt(3) / 2])
    rng = np.random.default_rng(5)
    state = gf.State(pos, rng.normal(size=pos.shape), np.zeros(len(pos)),
                     np.zeros(len(pos)), box)
    scene = _scene(gf.Disk())
    sim = gf.Simulation(scene, state)
    cells = sim.engine.cells
    counts = np.bincount(cells.of_body, minlength=len(cells.occupancy))
    assert counts.max() <= cell_capacity(scene.shape, sim.engine.geo)
    e0 = _energy(scene, sim.state)
    sim.advance(2.0, record=False)
    assert sim.counters["collisions"] > 5000
    assert find_overlaps(scene, sim.state) == []
    assert abs(_energy(scene, sim.state) - e0) <= 1e-12 * e0


def test_find_overlaps_of_bodies_piled_on_one_point():
    """Cell tables grow to whatever the positions need: 30 dumbbells on one point
    overlap pairwise (435 pairs), and the engine refuses them naming pairs."""
    scene = _scene(gf.FusedDisks.dumbbell(1.0))
    n = 30
    state = gf.State(np.full((n, 2), 5.0), np.zeros((n, 2)), np.linspace(0, 3, n),
                     np.zeros(n), np.array([20.0, 20.0]))
    pairs = find_overlaps(scene, state)
    assert pairs == [(i, j) for i in range(n) for j in range(i + 1, n)]
    with pytest.raises(gf.OverlapError, match=r"435 overlapping pairs.*\(0, 1\)"):
        gf.Simulation(scene, state)


def test_the_event_loop_is_compiled_without_reference_counting():
    """numba's reference counting costs two atomic operations per array argument per
    call (docs/performance.md): every function of the loop is compiled without it."""
    import numba
    from granflow.integrators.event_driven import loop_for
    loop = loop_for(_scene(gf.FusedDisks.dumbbell(1.0), 0.8, gf.LeesEdwards(1.0)), False)
    own = [f for f in vars(loop).values() if isinstance(f, numba.core.registry.CPUDispatcher)
           and f.py_func.__module__ == loop.__name__]
    assert {"run", "predict_collisions", "collide", "cross"} <= {f.__name__ for f in own}
    assert all(f.targetoptions.get("_nrt") is False for f in own)


def test_prefetching_changes_no_trajectory():
    """Large systems (PREFETCH_MIN_BODIES) run the loop variant that prefetches the next
    event's data, with the event entries in one record per body: hints and layout
    change no value, the same collisions run to the last bit, here for sheared disks
    (cell crossings through sliding bands, image rows) and in a small box (stencil
    cells wrapping around it)."""
    from granflow.integrators.event_driven import PREFETCH_MIN_BODIES, loop_for
    scene = _scene(gf.Disk(), 0.8, gf.LeesEdwards(1.0))
    for n in (400, 40):
        assert n < PREFETCH_MIN_BODIES
        state = gf.initial_state(scene, n, 0.5, seed=6)
        plain, hinted = gf.Simulation(scene, state), gf.Simulation(scene, state)
        hinted.engine.loops[True] = loop_for(scene, True, prefetch=True)
        hinted.engine._lay_out_events(True)
        assert (hinted.engine.calendar.pair_time.strides
                != plain.engine.calendar.pair_time.strides)
        first, second = plain.advance(3.0), hinted.advance(3.0)
        assert hinted.engine.loops[True].PREFETCH and not plain.engine.loops[True].PREFETCH
        assert len(first) > 100 * n / 40
        np.testing.assert_array_equal(first.time, second.time)
        np.testing.assert_array_equal(first.impulse, second.impulse)
        np.testing.assert_array_equal(plain.state.velocities, hinted.state.velocities)
