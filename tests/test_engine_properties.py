"""The engine's invariants on random small systems drawn by hypothesis: any built-in
shape (disks, dumbbells from L/D = 0 to 2), periodic boxes (elastic or inelastic) or
sheared ones (inelastic), 8-60 bodies, a few short advances. After every advance: no
overlaps; in a periodic box linear momentum unchanged and the kinetic energy lost equal
to the log's energy_lost; under Lees-Edwards the y momentum unchanged (the images move
along x). And the restitution law itself on every logged collision: the energy it
lost is (1 - e)/(1 + e) J^2 K / 2 of the impulse J it exchanged
(granflow.testing.check_logged_restitution), which in a periodic box also accounts for
the fall of the states' kinetic energy (for e = 1: none, to rounding)."""

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings, strategies as st

import granflow as gf
from granflow.testing import check_logged_restitution, find_overlaps

# relative rounding allowed per collision-sized quantity; the sums below carry up to
# ~1e5 collisions, each exact to a few ulps
ROUND = 1e-11


@st.composite
def small_systems(draw):
    if draw(st.booleans()):
        shape = gf.Disk(draw(st.floats(0.5, 2.0)))
    else:
        aspect = draw(st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 2.0)))
        shape = gf.FusedDisks.dumbbell(aspect, diameter=draw(st.floats(0.5, 2.0)))
    if draw(st.booleans()):  # sheared systems reach steady states only when inelastic
        boundary, e = gf.LeesEdwards(draw(st.floats(0.1, 3.0))), draw(st.floats(0.6, 0.99))
    else:
        boundary, e = gf.Periodic(), draw(st.one_of(st.just(1.0), st.floats(0.6, 1.0)))
    scene = gf.Scene(shape, gf.NormalRestitution(e), boundary)
    n = draw(st.integers(8, 60))
    phi = draw(st.floats(0.05, 0.55))
    steps = draw(st.lists(st.floats(0.02, 0.5), min_size=1, max_size=3))
    return scene, n, phi, draw(st.integers(0, 2 ** 31 - 1)), steps


def _kinetic(scene, state):
    return float(sum(state.kinetic_energy(scene.shape)))


def _contact_speed_bound(scene, states):
    """A bound on the contact velocities |g| of the collisions between ``states``: twice
    the largest |v| + R |w| seen in them (R the bounding radius), plus the velocity
    jump of the sheared images, shear_rate x ly. (In a periodic box the energy only
    falls, so the first state bounds every speed; under shear the bodies heat a little
    over these short advances, and check_logged_restitution's ROUND has a factor 16 of
    margin over the few EPS |g| rounding it must cover.)"""
    sh = scene.shape
    vmax = max(float(np.hypot(*s.velocities.T).max()) for s in states)
    wmax = max(float(np.abs(s.angular_velocities).max()) for s in states)
    jump = scene.boundary.shear_rate * states[0].box[1]
    return 2.0 * (vmax + sh.bounding_radius * wmax) + jump


@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(small_systems())
def test_random_small_systems_keep_the_invariants(system):
    scene, n, phi, seed, steps = system
    try:
        state = gf.initial_state(scene, n, phi, seed=seed)
    except gf.ParameterError:  # a box under 3 interaction ranges, or no lattice fits
        assume(False)
    sim = gf.Simulation(scene, state)
    mass = scene.shape.mass
    p0 = mass * state.velocities.sum(axis=0)
    k0 = _kinetic(scene, state)
    scale = mass * math.sqrt(2.0 * k0 * n)  # bounds sum |m v|
    lost = 0.0
    by_law = 0.0
    e = scene.rule.e
    for dt in steps:
        before = sim.state
        try:
            log = sim.advance(dt)
        except gf.InelasticCollapse:
            assert e < 1.0  # elastic systems never collapse
            return
        assert find_overlaps(scene, sim.state) == []
        p = mass * sim.state.velocities.sum(axis=0)
        # the law on every collision (vacuous for e = 1, whose loss is compiled out:
        # there the states' kinetic energy below is the check)
        by_law += float(check_logged_restitution(
            scene.shape, log, e, _contact_speed_bound(scene, [before, sim.state])).sum())
        if isinstance(scene.boundary, gf.Periodic):
            lost += float(log.energy_lost.sum())
            np.testing.assert_allclose(p, p0, rtol=0, atol=ROUND * scale)
            k = _kinetic(scene, sim.state)
            assert abs((k0 - k) - lost) <= ROUND * k0 * max(1, len(log)) ** 0.5
            # the states' kinetic energy fell by what the law predicts (0 if e = 1)
            assert abs((k0 - k) - by_law) <= ROUND * k0 * max(1, len(log)) ** 0.5
        else:
            assert abs(p[1] - p0[1]) <= ROUND * scale
