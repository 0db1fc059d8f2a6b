"""Mixtures: several species of one shape type in one scene (``gf.Species``).

Bidisperse disks (diameters 1 and 1.4, 50/50, the heavier of the same density) at area
fraction 0.5, elastic in a periodic box and inelastic under shear; dumbbells with 20 %
disks (both ``FusedDisks``); the run file, resume, the scene file and the flag, and
equipartition between species of different masses.
"""

import math
import pickle

import h5py
import numpy as np
import pytest

import granflow as gf
from granflow import config
from granflow.cli import main
from granflow.io.read import stored_state
from granflow.statistics import mean_with_error
from granflow.testing import check_rule_conservation, find_overlaps

N = 120
PHI = 0.5
BIG = gf.Disk(1.4, mass=1.96)            # the density of the unit disk
BIDISPERSE = gf.Species([(gf.Disk(1.0), 0.5), (BIG, 0.5)])
DUMBBELLS_AND_DISKS = gf.Species([(gf.FusedDisks.dumbbell(1.0), 0.8),
                                  (gf.FusedDisks.dumbbell(0.0), 0.2)])


def masses(shape, state):
    return np.array([m.mass for m in shape.members])[state.species]


def momentum(shape, state):
    return (masses(shape, state)[:, None] * state.velocities).sum(axis=0)


def energy(shape, state):
    return sum(state.kinetic_energy(shape))


def logged_loss_law(shape, state, log, e):
    """The energy each logged collision must lose for restitution e, with each body's
    own mass and inertia: (1 - e) / (1 + e) J^2 K / 2, K = 1/m_i + 1/m_j (+ the arm
    terms (ca x n)^2 / I_i + (cb x n)^2 / I_j for rotating shapes)."""
    m = masses(shape, state)
    inertia = np.array([s.moment_of_inertia for s in shape.members])[state.species]
    p = np.asarray(log.impulse)
    j = np.hypot(p[:, 0], p[:, 1])
    n = p / j[:, None]
    k = 1.0 / m[log.i] + 1.0 / m[log.j]
    if type(shape).rotating:
        ca = np.asarray(log.contact)
        cb = ca + np.asarray(log.separation)
        k += ((ca[:, 0] * n[:, 1] - ca[:, 1] * n[:, 0]) ** 2 / inertia[log.i]
              + (cb[:, 0] * n[:, 1] - cb[:, 1] * n[:, 0]) ** 2 / inertia[log.j])
    return (1.0 - e) / (1.0 + e) * 0.5 * j * j * k


def test_species_checks_and_counts():
    with pytest.raises(gf.ParameterError, match="one shape type.*FusedDisks.dumbbell"):
        gf.Species([(gf.FusedDisks.dumbbell(1.0), 0.8), (gf.Disk(1.0), 0.2)])
    with pytest.raises(gf.ParameterError, match="sum to 1 \\(within 1e-09\\)"):
        gf.Species([(gf.Disk(1.0), 0.5), (BIG, 0.6)])
    with pytest.raises(gf.ParameterError, match="must be > 0"):
        gf.Species([(gf.Disk(1.0), 1.5), (BIG, -0.5)])
    assert BIDISPERSE.counts(101) == [51, 50]
    third = gf.Species([(gf.Disk(1.0), 1 / 3), (gf.Disk(1.2), 1 / 3), (BIG, 1 / 3)])
    assert third.counts(100) == [34, 33, 33] and third.counts(2 ** 10) == [342, 341, 341]
    assert type(BIDISPERSE).rotating is False and type(DUMBBELLS_AND_DISKS).rotating
    assert DUMBBELLS_AND_DISKS.bounding_radius == 1.0
    assert gf.shapes.from_dict(BIDISPERSE.to_dict()) == BIDISPERSE
    padded = gf.Species([(gf.FusedDisks.dumbbell(1.0), 0.5),
                         (gf.FusedDisks([[0.0, 0.0]], 1.4), 0.5)])
    table = padded.param_table()
    assert table.shape == (2, 4 + 3 * 2 + 3) and table[1, 0] == 1.0
    assert np.array_equal(table[1, :10], padded.members[1].params()) and not table[1, 10:].any()
    assert pickle.loads(pickle.dumps(BIDISPERSE)) == BIDISPERSE


@pytest.fixture(scope="module")
def bidisperse_state():
    scene = gf.Scene(BIDISPERSE, gf.NormalRestitution(1.0), gf.Periodic())
    return scene, gf.initial_state(scene, N, PHI, seed=3)


def test_initial_state_places_the_species_by_number_at_the_area_fraction(bidisperse_state):
    scene, state = bidisperse_state
    assert np.bincount(state.species).tolist() == [60, 60]
    areas = np.array([s.area for s in BIDISPERSE.members])[state.species]
    assert areas.sum() / np.prod(state.box) == pytest.approx(PHI, rel=1e-12)
    assert find_overlaps(scene, state) == []
    assert np.abs(momentum(BIDISPERSE, state)).max() < 1e-12
    assert energy(BIDISPERSE, state) == pytest.approx(N, rel=1e-12)   # T = 1
    again = gf.initial_state(scene, N, PHI, seed=3)
    assert np.array_equal(again.species, state.species)
    assert np.array_equal(again.positions, state.positions)


def test_elastic_periodic_mixture_conserves_momentum_and_energy(bidisperse_state):
    scene, state = bidisperse_state
    sim = gf.Simulation(scene, state)
    log = sim.advance(4.0)
    end = sim.state
    assert sim.counters["collisions"] > 1000
    # both sizes collide with both
    kinds = {tuple(sorted(p)) for p in zip(state.species[log.i], state.species[log.j])}
    assert kinds == {(0, 0), (0, 1), (1, 1)}
    assert np.array_equal(end.species, state.species)
    assert np.abs(momentum(BIDISPERSE, end) - momentum(BIDISPERSE, state)).max() < 1e-12
    assert energy(BIDISPERSE, end) == pytest.approx(energy(BIDISPERSE, state), rel=1e-12)
    assert sim.energy_lost == 0.0
    assert find_overlaps(scene, end) == []


def test_sheared_inelastic_mixture_loses_the_energy_the_rule_gives():
    scene = gf.Scene(BIDISPERSE, gf.NormalRestitution(0.8), gf.Periodic())
    state = gf.initial_state(scene, N, PHI, seed=4)
    sim = gf.Simulation(scene, state)
    log = sim.advance(1.5)
    end = sim.state
    # momentum exactly (to rounding) conserved; the loss recorded and as the rule says
    assert np.abs(momentum(BIDISPERSE, end) - momentum(BIDISPERSE, state)).max() < 1e-12
    lost = energy(BIDISPERSE, state) - energy(BIDISPERSE, end)
    assert sim.energy_lost == pytest.approx(lost, rel=1e-10)
    np.testing.assert_allclose(log.energy_lost, logged_loss_law(BIDISPERSE, state, log, 0.8),
                               rtol=1e-9, atol=1e-13)
    check_rule_conservation(gf.NormalRestitution(0.8), gf.Disk(1.0), BIG, examples=50)
    # under shear: y momentum is conserved, the loss is the rule's, no overlaps
    sheared = gf.Scene(BIDISPERSE, gf.NormalRestitution(0.8), gf.LeesEdwards(1.0))
    state = gf.initial_state(sheared, N, PHI, seed=4)
    sim = gf.Simulation(sheared, state)
    log = sim.advance(3.0)
    end = sim.state
    assert len(log) > 1000
    assert abs(momentum(BIDISPERSE, end)[1] - momentum(BIDISPERSE, state)[1]) < 1e-12
    np.testing.assert_allclose(log.energy_lost, logged_loss_law(BIDISPERSE, state, log, 0.8),
                               rtol=1e-9, atol=1e-13)
    assert sim.energy_lost == pytest.approx(log.energy_lost.sum(), rel=1e-12)
    assert find_overlaps(sheared, end) == []


def test_dumbbells_with_20_percent_disks(tmp_path):
    scene = gf.Scene(DUMBBELLS_AND_DISKS, gf.NormalRestitution(0.9), gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 100, 0.4, seed=5)
    assert np.bincount(state.species).tolist() == [80, 20]
    assert not state.angular_velocities[state.species == 1].any()   # disks do not spin
    sim = gf.Simulation(scene, state)
    log = sim.advance(1.0)
    assert len(log) > 200
    np.testing.assert_allclose(log.energy_lost,
                               logged_loss_law(DUMBBELLS_AND_DISKS, state, log, 0.9),
                               rtol=1e-9, atol=1e-13)
    end = sim.state
    assert abs(momentum(DUMBBELLS_AND_DISKS, end)[1]
               - momentum(DUMBBELLS_AND_DISKS, state)[1]) < 1e-12
    assert np.abs(end.angular_velocities[end.species == 1]).max() < 1e-12  # rounding
    assert find_overlaps(scene, end) == []
    res = sim.run(strain=3, equilibrate=0.5, sample_every=0.25, progress=False,
                  out=tmp_path / "mix.h5")
    for name in ("S", "S[0]", "theta_p[0]", "T", "T[0]", "T[1]", "Tw[0]", "Tx[1]",
                 "skewness_vx[1]", "kurtosis_w[0]"):
        assert math.isfinite(res[name].value), name
    for absent in ("S[1]", "Tw[1]", "kurtosis_w[1]"):
        assert absent not in res
    # the mixture's T is the fluctuation energy per degree of freedom
    t = res.observables["temperature"]
    n, n_o = 100, 80
    expected = (n * (t["Tx"].value + t["Ty"].value) + n_o * t["Tw"].value) / (2 * n + n_o)
    assert t["T"].value == pytest.approx(expected, rel=0.02)
    back = gf.load(tmp_path / "mix.h5")
    assert back["T[1]"].value == res["T[1]"].value and back["S[0]"].value == res["S[0]"].value
    # <omega> is over the bodies that spin (the dumbbells), not the smooth disks' zeros
    assert scene.spins == (True, False)
    mean_spin = gf.observables.MeanAngularVelocity()
    mean_spin.start(scene, end)
    mean_spin.sample(end)
    assert mean_spin.series()["omega_mean"][0] == pytest.approx(
        end.angular_velocities[end.species == 0].mean(), rel=1e-12)


def test_run_file_round_trip_and_resume_bit_for_bit(tmp_path):
    scene = gf.Scene(BIDISPERSE, gf.NormalRestitution(0.8), gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, N, PHI, seed=6)
    whole = gf.Simulation(scene, state)
    ref = whole.run(strain=2, equilibrate=0.5, sample_every=0.25, out=tmp_path / "w.h5",
                    progress=False)
    part = gf.Simulation(scene, state)
    part.run(strain=1, equilibrate=0.5, sample_every=0.25, out=tmp_path / "p.h5",
             progress=False)
    del part
    resumed = gf.resume(tmp_path / "p.h5")
    res = resumed.run(strain=2, progress=False)
    a, b = whole.state, resumed.state
    for field in ("positions", "velocities", "angles", "angular_velocities", "species"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert res["T[0]"].value == ref["T[0]"].value and res["T"].value == ref["T"].value
    stored_scene, stored = stored_state(tmp_path / "w.h5")
    assert stored_scene.shape == BIDISPERSE
    assert np.array_equal(stored.species, a.species)
    with h5py.File(tmp_path / "w.h5", "r") as f:
        assert f["state/species"].dtype.kind == "i"
        assert f.attrs["area_fraction"] == pytest.approx(PHI, rel=1e-12)


def test_files_without_species_read_as_species_0(tmp_path):
    scene = gf.Scene(gf.Disk(), gf.NormalRestitution(0.8), gf.Periodic())
    state = gf.initial_state(scene, 40, 0.3, seed=1)
    gf.Simulation(scene, state).run(strain=0.5, equilibrate=0.1, sample_every=0.25,
                                    out=tmp_path / "old.h5", progress=False)
    with h5py.File(tmp_path / "old.h5", "a") as f:   # as a file written before mixtures
        del f["state/species"]
        del f["checkpoint/engine/species"]
        for name in f["checkpoint/observables"]:
            f["checkpoint/observables"][name].pop("last_state/species", None)
    assert not stored_state(tmp_path / "old.h5")[1].species.any()
    sim = gf.resume(tmp_path / "old.h5")
    sim.run(strain=1.0, progress=False)
    assert not sim.state.species.any()


def test_scene_file_and_flag(tmp_path, capsys):
    text = """
    n = 50
    area_fraction = 0.3
    [[species]]
    shape = "dumbbell"
    aspect = 1.0
    fraction = 0.8
    [[species]]
    shape = "disk"
    diameter = 1.4
    fraction = 0.2
    """
    path = tmp_path / "mix.toml"
    path.write_text("\n".join(line.strip() for line in text.splitlines()))
    scene = config.build_scene(config.merged(config.read_toml(path)))
    assert scene.shape == gf.Species([(gf.FusedDisks.dumbbell(1.0), 0.8),
                                      (gf.FusedDisks([[0.0, 0.0]], 1.4), 0.2)])
    flags = config.merged({"species": ["dumbbell aspect=1 fraction=0.8",
                                       "disk diameter=1.4 fraction=0.2"]})
    assert config.build_scene(flags).shape == scene.shape
    bad = path.read_text().replace("diameter = 1.4", "diametr = 1.4")
    path.write_text(bad)
    with pytest.raises(gf.ParameterError, match="no parameter 'diametr'"):
        config.build_scene(config.merged(config.read_toml(path)))
    with pytest.raises(gf.ParameterError, match="species replaces aspect"):
        config.merged({"species": ["disk fraction=1"], "aspect": 2.0})
    with pytest.raises(gf.ParameterError, match="needs fraction"):
        config.merged({"species": ["disk diameter=1.4"]})
    assert main(["run", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--species 'NAME KEY=VALUE ...'" in text and "repeatable" in text
    out = tmp_path / "flag.h5"
    assert main(["run", "--species", "dumbbell aspect=1 fraction=0.8", "--species",
                 "disk diameter=1.4 fraction=0.2", "--n", "50", "--area-fraction", "0.3",
                 "--restitution", "0.9", "--strain", "0.5", "--equilibrate", "0.2",
                 "--sample-every", "0.25", "--out", str(out), "--no-progress"]) == 0
    assert "50 bodies in 2 species (40 dumbbells L/D 1, 10 disks of diameter 1.4)" in \
        capsys.readouterr().out
    assert np.bincount(stored_state(out)[1].species).tolist() == [40, 10]


def test_equipartition_between_species_of_different_masses(bidisperse_state):
    """Elastic, periodic, no shear: both species at one temperature.

    The test is on the per-sample difference T[0] - T[1], whose blocking error holds
    the correlations in time and between the species (energy is conserved, so they are
    anticorrelated); the mean difference must lie within 4 of its standard errors plus
    the finite-N bias of a microcanonical system with fixed total momentum (relative
    order 1/N, < 0.02 here)."""
    scene, state = bidisperse_state
    sim = gf.Simulation(scene, state, observables=[gf.observables.GranularTemperature(),
                                                   gf.observables.Profiles()])
    res = sim.run(strain=30, equilibrate=2, sample_every=0.2, progress=False)
    temperature = sim.observables[0]
    cut = temperature.resolve_cut()
    series = temperature.derived_series(cut)
    diff = mean_with_error(series["T[0]"] - series["T[1]"], cut)
    assert abs(diff.value) <= 4.0 * diff.error + 0.02, diff
    t0 = mean_with_error(series["T[0]"], cut)
    assert t0.value == pytest.approx(1.0, abs=0.1)
    # the profiles weigh each body by its own mass: the slabs' T average to the box's
    # (12 bodies per slab, equal on average: within 3 %; one mean mass for all would
    # give (m_0 + m_1)(1/m_0 + 1/m_1) / 4 = 1.118 times it)
    profile_t = res.observables["profiles"]["T"].value
    assert np.mean(profile_t) == pytest.approx(res["T"].value, rel=0.03)
    assert np.mean(res.observables["profiles"]["area_fraction"].value) == \
        pytest.approx(PHI, rel=1e-9)


def test_a_target_error_may_name_a_species_result():
    """T[1] is known before the run starts (``Observable.species_results``): a run
    stops on it, relative as T is, and refuses a species that does not exist."""
    scene = gf.Scene(DUMBBELLS_AND_DISKS, gf.NormalRestitution(0.8), gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 60, 0.4, seed=1)
    with pytest.raises(gf.ParameterError, match=r"names 'T\[2\]'.*T\[1\]"):
        gf.Simulation(scene, state).run(strain=5, target_error={"T[2]": 0.05},
                                        progress=False)
    sim = gf.Simulation(scene, state)
    res = sim.run(strain=400, equilibrate=5, sample_every=0.2, progress=False,
                  target_error={"T[1]": 0.04})
    assert res["T[1]"].error <= 0.04 * res["T[1]"].value
    assert res.info["strain"] < 400          # it stopped on the target, not the cap
