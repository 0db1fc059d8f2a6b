"""The engine's invariants on random small systems drawn by hypothesis: any built-in
shape (disks, dumbbells from L/D = 0 to 2), periodic boxes (elastic or inelastic) or
sheared ones (inelastic), 8-60 bodies, a few short advances. After every advance: no
overlaps; in a periodic box linear momentum unchanged and the kinetic energy lost equal
to the log's energy_lost; under Lees-Edwards the y momentum unchanged (the images move
along x)."""

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings, strategies as st

import granflow as gf
from granflow.testing import find_overlaps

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
    for dt in steps:
        try:
            log = sim.advance(dt)
        except gf.InelasticCollapse:
            assert scene.rule.e < 1.0  # elastic systems never collapse
            return
        assert find_overlaps(scene, sim.state) == []
        p = mass * sim.state.velocities.sum(axis=0)
        if isinstance(scene.boundary, gf.Periodic):
            lost += float(log.energy_lost.sum())
            np.testing.assert_allclose(p, p0, rtol=0, atol=ROUND * scale)
            k = _kinetic(scene, sim.state)
            assert abs((k0 - k) - lost) <= ROUND * k0 * max(1, len(log)) ** 0.5
            if scene.rule.e == 1.0:
                assert lost == 0.0
        else:
            assert abs(p[1] - p0[1]) <= ROUND * scale
