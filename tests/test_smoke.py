"""Smoke test: the default scene runs without overlaps (full tests in other modules)."""

import granflow as gf


def test_default_scene_runs_without_overlap():
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 216, 0.5, seed=1)
    sim = gf.Simulation(scene, state)
    log = sim.advance(2.0)
    assert len(log) > 1000
    assert gf.testing.find_overlaps(scene, sim.state) == []
