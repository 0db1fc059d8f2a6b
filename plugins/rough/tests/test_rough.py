"""The rough rule: granflow's contract kit for several (e, beta, mu), its tangential law
and Coulomb bound on random contacts, beta = -1 against the built-in rule on a run, the
engine's energy record on runs of rough disks and dumbbells, files and parameters."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

import granflow as gf
from granflow import registry
from granflow.testing import (ObservableContract, RuleContract, check_collision,
                              find_overlaps)
from granflow.testing import strategies as gst
from granflow.testing.contract import (ROUND, apply_impulse, contact_velocity,
                                       random_touching_collision)
from granflow_rough import RoughRestitution, SpinTemperature, contact_masses, temperatures

DISK = gf.FusedDisks.dumbbell(0.0)  # a rough disk: FusedDisks rotates, gf.Disk does not
DUMBBELL = gf.FusedDisks.dumbbell(1.0)


def rotating_shapes():
    """Shapes whose scenes integrate spins: disks (dumbbell(0)), dumbbells, unions."""
    return st.one_of(gst.dumbbells(0.0, 0.0), gst.dumbbells(), gst.fused_disks())


def collide(rule, shape_a, body_a, shape_b, body_b):
    """``check_collision`` (conservation, the energy record, the declared normal law),
    plus the slip c before and after and the impulse's parts."""
    a2, b2, info = check_collision(rule, shape_a, body_a, shape_b, body_b)
    n, ca, cb = info["n"], info["ca"], info["cb"]
    t = np.array([-n[1], n[0]])
    k_nn, k_nt, k_t = contact_masses(1.0 / shape_a.mass, 1.0 / shape_b.mass,
                                     1.0 / shape_a.moment_of_inertia,
                                     1.0 / shape_b.moment_of_inertia, n[0], n[1], ca[0],
                                     ca[1], cb[0], cb[1])
    g0, g1 = info["g"], contact_velocity(a2, b2, ca, cb)
    lever = k_nt / k_nn
    info.update(t=t, g1=g1, k_nn=k_nn, k_t=k_t, lever=lever,
                c0=float(g0 @ t) - lever * float(g0 @ n),
                c1=float(g1 @ t) - lever * float(g1 @ n),
                pn=float(info["impulse"] @ n), pt=float(info["impulse"] @ t))
    return info


# --- granflow's contract kit, one line per configuration ----------------------------

class TestRoughDumbbells(RuleContract):
    rule = RoughRestitution(0.9, 0.0)


class TestPerfectlyRoughDisks(RuleContract):
    rule, shape = RoughRestitution(0.8, 1.0), DISK


class TestSmooth(RuleContract):  # beta = -1: the built-in impulse
    rule = RoughRestitution(0.7, -1.0)


class TestSlidingDisks(RuleContract):
    rule, shape = RoughRestitution(0.9, 0.5, mu=0.1), DISK


class TestSlidingDumbbells(RuleContract):
    rule = RoughRestitution(0.6, 0.8, mu=0.2)


class TestElasticPerfectlyRough(RuleContract):  # e = 1, beta = 1: no energy lost
    rule, shape = RoughRestitution(1.0, 1.0), DISK


class TestElasticNormalLossyTangential(RuleContract):  # e = 1, beta = 0: loses energy
    rule, shape = RoughRestitution(1.0, 0.0), DISK


# --- the law on random contacts -----------------------------------------------------

def contacts(data, shapes):
    """A touching, approaching pair of two shapes drawn from ``shapes``."""
    return data.draw(gst.touching_collisions(data.draw(shapes), data.draw(shapes)))


@settings(max_examples=60, deadline=None)
@given(st.data(), gst.reals(0.05, 1.0), gst.reals(-1.0, 1.0))
def test_disks_reverse_the_tangential_contact_velocity_by_beta(data, e, beta):
    """Disks of any diameters and masses: g_t' = -beta g_t and g_n' = -e g_n (Walton),
    the energy lost (1 - e^2) g_n^2 / (2 K_nn) + (1 - beta^2) g_t^2 / (2 K_t)."""
    info = collide(RoughRestitution(e, beta), *contacts(data, gst.dumbbells(0.0, 0.0)))
    n, t, g0, g1 = info["n"], info["t"], info["g"], info["g1"]
    tol = 8.0 * ROUND * info["gmag"]
    assert abs(info["lever"]) <= 1e-12  # arms along n
    assert float(g1 @ t) == pytest.approx(-beta * float(g0 @ t), abs=tol)
    assert float(g1 @ n) == pytest.approx(-e * float(g0 @ n), abs=tol)
    gn, gt = float(g0 @ n), float(g0 @ t)
    lost = 0.5 * ((1 - e * e) * gn * gn / info["k_nn"] + (1 - beta * beta) * gt * gt
                  / info["k_t"])
    assert -info["dE"] == pytest.approx(lost, rel=1e-9, abs=info["tol_e"])


@settings(max_examples=60, deadline=None)
@given(st.data(), gst.reals(0.05, 1.0), gst.reals(-1.0, 1.0))
def test_any_shape_reverses_the_slip_by_beta(data, e, beta):
    """Off-centre contacts: the slip c = g_t - (K_nt / K_nn) g_n obeys c' = -beta c,
    g_n' = -e g_n, and the energy lost is (1 - e^2) g_n^2 / (2 K_nn) + (1 - beta^2) c^2
    / (2 K_t) (rule.py)."""
    info = collide(RoughRestitution(e, beta),
                   *contacts(data, st.one_of(gst.dumbbells(0.1, 1.0), gst.fused_disks())))
    scale = info["gmag"] * (1.0 + abs(info["lever"]))
    assert info["c1"] == pytest.approx(-beta * info["c0"], abs=16.0 * ROUND * scale)
    gn = float(info["g"] @ info["n"])
    lost = 0.5 * ((1 - e * e) * gn * gn / info["k_nn"]
                  + (1 - beta * beta) * info["c0"] ** 2 / info["k_t"])
    assert -info["dE"] == pytest.approx(lost, rel=1e-9, abs=info["tol_e"])


@settings(max_examples=80, deadline=None)
@given(st.data(), gst.reals(0.05, 1.0), gst.reals(-0.9, 1.0), gst.reals(0.01, 1.0))
def test_coulomb_bound_and_sliding(data, e, beta, mu):
    """|P_t| <= mu P_n on every contact; a contact the beta law would take outside the
    cone slides on its edge (|P_t| = mu P_n, P_t against the slip, the slip reduced,
    not reversed beyond -beta c), the others stick (c' = -beta c)."""
    shape = data.draw(st.sampled_from([DISK, DUMBBELL, gf.FusedDisks.dumbbell(0.4)]))
    c = data.draw(gst.touching_collisions(shape, shape))
    info = collide(RoughRestitution(e, beta, mu), *c)
    free = collide(RoughRestitution(e, beta), *c)  # the same contact without the limit
    pn, pt = info["pn"], info["pt"]
    tol = 16.0 * ROUND * (abs(pn) + abs(pt))
    assert pn > 0.0
    assert abs(pt) <= mu * pn + tol
    c0, c1 = info["c0"], info["c1"]
    slip_tol = 16.0 * ROUND * info["gmag"] * (1.0 + abs(info["lever"]))
    cone = mu * free["pn"]
    assume(abs(abs(free["pt"]) - cone) > 1e-9 * cone)  # clearly on one side
    if abs(free["pt"]) > cone:  # slides
        assert abs(pt) == pytest.approx(mu * pn, rel=1e-12, abs=tol)
        assert pt * c0 <= 0.0
        assert min(c0, -beta * c0) - slip_tol <= c1 <= max(c0, -beta * c0) + slip_tol
        if shape is DISK:  # Luding et al. (1998): beta_eff = -1 + mu (1+e)(1+1/q)|g_n|/|g_t|
            q = 4.0 * shape.moment_of_inertia / (shape.mass * 1.0)
            gn = abs(float(info["g"] @ info["n"]))
            beta_eff = -1.0 + mu * (1.0 + e) * (1.0 + 1.0 / q) * gn / abs(c0)
            assert c1 == pytest.approx(-beta_eff * c0, abs=slip_tol)
    else:
        assert info["impulse"].tolist() == free["impulse"].tolist()


def test_sliding_happens_and_sticking_happens():
    """Both branches are reached on random contacts of rough disks with mu = 0.1."""
    rng = np.random.default_rng(4)
    slides = 0
    for _ in range(200):
        a, b = random_touching_collision(DISK, DISK, rng)
        info = collide(RoughRestitution(0.9, 0.5, 0.1), DISK, a, DISK, b)
        slides += abs(info["pt"]) >= 0.1 * info["pn"] * (1 - 1e-12)
    assert 20 < slides < 180


@settings(max_examples=100, deadline=None)
@given(st.data(), gst.reals(0.05, 1.0), gst.reals(-1.0, 1.0),
       st.one_of(st.none(), gst.reals(0.001, 5.0)), gst.vectors(10.0))
def test_conservation_on_any_rotating_shapes(data, e, beta, mu, origin):
    """Momentum, angular momentum about any point, no energy created, the energy
    record, no approach after, n . g' = -e n . g: any (e, beta, mu), any pair of
    rotating shapes (granflow.testing.check_collision)."""
    c = contacts(data, rotating_shapes())
    _, _, info = check_collision(RoughRestitution(e, beta, mu), *c, origin=origin)
    if e == 1.0 and (beta == -1.0 or (beta == 1.0 and mu is None)):
        assert abs(info["dE"]) <= info["tol_e"]


@settings(max_examples=50, deadline=None)
@given(st.data(), gst.reals(0.05, 1.0))
def test_beta_minus_one_is_the_built_in_impulse_bit_for_bit(data, e):
    c = contacts(data, rotating_shapes())
    _, _, rough = apply_impulse(RoughRestitution(e, -1.0), *c)
    _, _, smooth = apply_impulse(gf.NormalRestitution(e), *c)
    assert rough["impulse"].tolist() == smooth["impulse"].tolist()


# --- runs ---------------------------------------------------------------------------

def spun(scene, n, phi, seed):
    """initial_state without the melt: Maxwellian velocities and, the bodies having a
    rotational degree of freedom under a rough rule (``Scene.spins``), spins."""
    return gf.initial_state(scene, n, phi, seed=seed, melt=0.0)


def test_smooth_rough_rule_runs_bit_for_bit_like_normal_restitution():
    runs = []
    for rule in (RoughRestitution(0.8, -1.0), gf.NormalRestitution(0.8)):
        scene = gf.Scene(DUMBBELL, rule, gf.Periodic())
        sim = gf.Simulation(scene, spun(scene, 40, 0.3, seed=7))
        log = sim.advance(3.0)
        runs.append((sim.state, log))
    (s1, log1), (s2, log2) = runs
    assert len(log1) > 80
    for field in ("positions", "velocities", "angles", "angular_velocities"):
        np.testing.assert_array_equal(getattr(s1, field), getattr(s2, field))
    np.testing.assert_array_equal(log1.impulse, log2.impulse)
    np.testing.assert_array_equal(log1.energy_lost, log2.energy_lost)


@pytest.mark.parametrize("shape, rule", [
    (DISK, RoughRestitution(0.9, 0.3)),
    (DISK, RoughRestitution(0.9, 0.5, mu=0.1)),
    (DUMBBELL, RoughRestitution(0.8, 0.6, mu=0.3)),
], ids=["disks", "sliding disks", "sliding dumbbells"])
def test_the_engine_records_the_energy_the_state_loses(shape, rule):
    scene = gf.Scene(shape, rule, gf.Periodic())
    sim = gf.Simulation(scene, spun(scene, 40, 0.3, seed=3))
    s0 = sim.state
    e0, p0 = sum(s0.kinetic_energy(shape)), s0.velocities.sum(axis=0)
    log = sim.advance(3.0)
    s1 = sim.state
    e1 = sum(s1.kinetic_energy(shape))
    assert len(log) > 100
    assert e0 - e1 == pytest.approx(log.energy_lost.sum(), rel=1e-10)
    assert np.all(log.energy_lost >= -1e-12)
    np.testing.assert_allclose(s1.velocities.sum(axis=0), p0, atol=1e-12)
    assert find_overlaps(scene, s1) == []
    # the spins took part: their energy changed
    assert s1.kinetic_energy(shape)[1] != pytest.approx(s0.kinetic_energy(shape)[1],
                                                        rel=1e-3)


def test_a_run_file_with_the_rough_rule_reads_back_and_continues(tmp_path):
    scene = gf.Scene(DISK, RoughRestitution(0.9, 0.5, mu=0.2), gf.Periodic())
    state = spun(scene, 40, 0.3, seed=5)
    whole = gf.Simulation(scene, state)
    whole.run(strain=1.0, equilibrate=0.5, progress=False)
    part = gf.Simulation(scene, state)
    part.run(strain=0.5, equilibrate=0.5, out=tmp_path / "part.h5", progress=False)
    resumed = gf.resume(tmp_path / "part.h5")
    assert resumed.scene.rule == scene.rule
    resumed.run(strain=1.0, progress=False)
    for field in ("positions", "velocities", "angles", "angular_velocities"):
        np.testing.assert_array_equal(getattr(resumed.state, field),
                                      getattr(whole.state, field))


# --- parameters, registration, shapes -------------------------------------------------

def test_parameters_are_checked():
    for bad in ({"e": 0.0, "beta": 0.0}, {"e": 1.2, "beta": 0.0}, {"e": 0.9, "beta": 1.5},
                {"e": 0.9, "beta": -1.01}, {"e": 0.9, "beta": math.nan},
                {"e": 0.9, "beta": 0.0, "mu": 0.0}, {"e": 0.9, "beta": 0.0, "mu": -1.0},
                {"e": 0.9, "beta": 0.0, "mu": math.inf}):
        with pytest.raises(gf.ParameterError):
            RoughRestitution(**bad)


def test_dissipative_only_where_energy_can_be_lost():
    assert not RoughRestitution(1.0, -1.0).dissipative
    assert not RoughRestitution(1.0, -1.0, mu=0.5).dissipative  # no tangential impulse
    assert not RoughRestitution(1.0, 1.0).dissipative
    assert RoughRestitution(1.0, 1.0, mu=0.5).dissipative  # sliding loses energy
    assert RoughRestitution(1.0, 0.0).dissipative
    assert RoughRestitution(0.9, 1.0).dissipative


def test_files_name_the_rule_and_the_registry_rebuilds_it():
    for rule in (RoughRestitution(0.9, 0.5), RoughRestitution(0.7, -0.2, mu=0.25)):
        data = rule.to_dict()
        assert data["type"] == "RoughRestitution"
        assert registry.rebuild("rule", data) == rule
    assert registry.find("rule", "roughrestitution") is RoughRestitution
    assert registry.find("rule", "Rough") is RoughRestitution          # its alias
    assert gf.config.component("rule", {"type": "rough", "e": 0.9, "beta": 0.5}) \
        == RoughRestitution(0.9, 0.5)


def test_rough_disks_need_the_fused_disk():
    """gf.Disk compiles no rotation: a rough rule on it would change velocities and
    leave spins frozen. The rotating disk is FusedDisks.dumbbell(0.0): not oriented (its
    angle means nothing), but under a rough rule its spin is a degree of freedom."""
    assert gf.Disk.rotating is False
    with pytest.raises(gf.ParameterError, match="does not rotate"):
        gf.Scene(gf.Disk(), RoughRestitution(0.9, 0.5), gf.Periodic())
    assert type(DISK).rotating is True and not DISK.oriented
    assert DISK.moment_of_inertia == pytest.approx(DISK.mass / 8.0)  # q = 1/2
    assert gf.Scene(DISK, RoughRestitution(0.9, 0.5), gf.Periodic()).spins == (True,)
    assert gf.Scene(DISK, gf.NormalRestitution(0.9), gf.Periodic()).spins == (False,)
    assert gf.Scene(DUMBBELL, gf.NormalRestitution(0.9), gf.Periodic()).spins == (True,)


def test_granflow_measures_the_spin_of_sheared_rough_disks():
    """Rough disks under shear: initial_state spins them at T_omega = 1, and granflow's
    own observables count the spin - T_omega in GranularTemperature (about the run's
    mean spin) equals the plugin's T_rot (about each snapshot's mean) within 3 sigma
    plus the O(1/N) difference of the two means; <omega> in MeanAngularVelocity
    applies and is the mean of omega; T = (T_x + T_y + T_omega) / 3."""
    scene = gf.Scene(DISK, RoughRestitution(0.8, 0.6), gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 100, 0.4, seed=2)
    inertia = DISK.moment_of_inertia
    assert inertia * np.mean(state.angular_velocities ** 2) == pytest.approx(1.0)
    observables = gf.observables.paper(scene) + [SpinTemperature()]
    assert "angular_velocity" in [o.name for o in observables]
    res = gf.Simulation(scene, state).run(strain=30, equilibrate=5, sample_every=0.25,
                                          observables=observables, progress=False)
    tw, t_rot = res["Tw"], res["T_rot"]
    assert tw.value > 0.1 * res["T"].value                      # the spin was measured
    assert abs(tw.value - t_rot.value) < 3 * tw.error + 2 * tw.value / 100
    assert res["T"].value == pytest.approx(
        (res["Tx"].value + res["Ty"].value + tw.value) / 3.0, rel=1e-9)
    # rough disks in shear turn with the fluid, <omega> near -shear_rate / 2
    assert 0.5 < res["omega_scaled"].value < 1.5


# --- the observable -----------------------------------------------------------------

class TestSpinTemperature(ObservableContract):
    observable = SpinTemperature()
    scene = gf.Scene(DISK, RoughRestitution(0.9, 0.5, mu=0.2), gf.Periodic())


def test_spin_temperature_of_one_state():
    state = gf.State([[1.0, 1.0], [3.0, 3.0], [5.0, 5.0]],
                     [[1.0, 0.0], [-1.0, 0.0], [0.0, 3.0]], np.zeros(3), [1.0, 2.0, 3.0],
                     [10.0, 10.0])
    t_tr, t_rot = temperatures(state, DISK)
    # v about the mean (0, 1): |.|^2 = 2, 2, 4 -> m 8 / (2 (N - 1)); spins about 2
    assert t_tr == pytest.approx(2.0)
    assert t_rot == pytest.approx(DISK.moment_of_inertia * 2.0 / 2.0)
