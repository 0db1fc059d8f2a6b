"""The plugin rule: its law, granflow's contract kit (one line per configuration), the
engine and run files."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import granflow as gf
from granflow.testing import RuleContract, check_collision, find_overlaps
from granflow.testing import strategies as gst
from granflow.testing.contract import contact_velocity
from granflow_velocity_restitution import VelocityDependentRestitution, restitution

ROUND = 1e-12


def test_restitution_law():
    e_min, b = 0.6, 0.5
    assert restitution(e_min, b, 0.0) == 1.0
    assert restitution(e_min, b, 0.5) == pytest.approx(1.0 - 0.5 * 0.5 ** 0.75)  # 0.703
    crossover = ((1.0 - e_min) / b) ** (4.0 / 3.0)  # where 1 - b v^(3/4) = e_min
    assert restitution(e_min, b, 0.999 * crossover) > e_min
    assert restitution(e_min, b, 1.001 * crossover) == e_min
    assert restitution(e_min, b, 1e6) == e_min
    assert restitution(e_min, 0.0, 5.0) == 1.0


@settings(max_examples=300, deadline=None)
@given(gst.touching_collisions(), st.floats(0.05, 1.0), st.floats(0.0, 3.0))
def test_collisions_conserve_and_restitute_at_e_of_the_impact_speed(c, e_min, b):
    rule = VelocityDependentRestitution(e_min, b)
    shape_a, body_a, shape_b, body_b = c
    # momenta, energy, the recorded formula, and the declared law: the impulse along
    # n and n . g' = -e(v) n . g with the e that rule.normal_restitution promises
    a2, b2, info = check_collision(rule, *c)
    n, g = info["n"], info["g"]
    v = -float(g @ n)
    g1 = contact_velocity(a2, b2, info["ca"], info["cb"])
    e = restitution(e_min, b, v)
    assert info["e"] == e  # the law the kit checked is e(v)
    assert float(g1 @ n) == pytest.approx(e * v, abs=ROUND * info["gmag"] * 10)
    # energy lost (1 - e^2) v^2 / (2 K)
    lost = (1.0 - e * e) * v * v / (2.0 * info["K"])
    assert -info["dE"] == pytest.approx(lost, rel=1e-9, abs=info["tol_e"])


class TestOnDumbbells(RuleContract):
    rule = VelocityDependentRestitution(0.5, 0.8)


class TestOnDisks(RuleContract):
    rule, shape = VelocityDependentRestitution(0.5, 0.8), gf.Disk()


class TestElastic(RuleContract):  # e_min = 1: e(v) = 1, no energy lost
    rule = VelocityDependentRestitution(1.0, 0.8)


class _ClaimsConstant(VelocityDependentRestitution):
    """The kernel's e(v) declared as the constant e_min."""

    def normal_restitution(self, gn, since_a, since_b):
        return self.e_min


class _ClaimsConstantSuite(RuleContract):
    rule = _ClaimsConstant(0.5, 0.8)


def test_contract_kit_catches_a_law_the_kernel_does_not_keep():
    with pytest.raises(AssertionError, match="declares e = 0.5"):
        _ClaimsConstantSuite().test_collision_conserves_and_keeps_its_declared_law()


def test_parameters_are_checked():
    for bad in ({"e_min": 0.0, "b": 1.0}, {"e_min": 1.5, "b": 1.0},
                {"e_min": 0.5, "b": -1.0}, {"e_min": float("nan"), "b": 1.0}):
        with pytest.raises(gf.ParameterError):
            VelocityDependentRestitution(**bad)
    assert not VelocityDependentRestitution(0.5, 0.0).dissipative
    assert not VelocityDependentRestitution(1.0, 2.0).dissipative


def test_three_disks_that_collapse_with_constant_e_stop_colliding():
    """e = 0.02 < 7 - 4 sqrt(3): with a constant e three disks in a row collapse (granflow's
    tests/test_errors.py); with e(v) -> 1 as the impacts slow the sequence ends after a
    finite number of collisions, overlap-free and conserving momentum."""
    scene = gf.Scene(gf.Disk(), VelocityDependentRestitution(0.02, 1.0), gf.Periodic())
    state = gf.State([[2.0, 5.0], [3.3, 5.0], [5.0, 5.0]],
                     [[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0]], np.zeros(3), np.zeros(3),
                     [10.0, 10.0])
    sim = gf.Simulation(scene, state)
    e0 = sum(state.kinetic_energy(scene.shape))
    log = sim.advance(3.0)
    assert 3 <= len(log) < 100
    final = sim.state
    np.testing.assert_allclose(final.velocities.sum(axis=0), 0.0, atol=1e-14)
    assert find_overlaps(scene, final) == []
    e1 = sum(final.kinetic_energy(scene.shape))
    assert 0.0 < e1 < e0
    assert e0 - e1 == pytest.approx(log.energy_lost.sum(), rel=1e-12)


def test_cooling_dumbbells_lose_what_the_log_records():
    scene = gf.Scene(gf.FusedDisks.dumbbell(0.5), VelocityDependentRestitution(0.7, 0.3),
                     gf.Periodic())
    sim = gf.Simulation(scene, gf.initial_state(scene, 60, 0.4, seed=3))
    e0 = sum(sim.state.kinetic_energy(scene.shape))
    p0 = sim.state.velocities.sum(axis=0)
    log = sim.advance(5.0)
    assert len(log) > 200
    e1 = sum(sim.state.kinetic_energy(scene.shape))
    assert e0 - e1 == pytest.approx(log.energy_lost.sum(), rel=1e-10)
    np.testing.assert_allclose(sim.state.velocities.sum(axis=0), p0, atol=1e-12)
    assert find_overlaps(scene, sim.state) == []


def test_a_run_file_with_the_plugin_rule_continues_bit_for_bit(tmp_path):
    scene = gf.Scene(gf.Disk(), VelocityDependentRestitution(0.7, 0.3), gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, 40, 0.4, seed=5)
    whole = gf.Simulation(scene, state)
    whole.run(strain=2, equilibrate=1, progress=False)
    part = gf.Simulation(scene, state)
    part.run(strain=1, equilibrate=1, out=tmp_path / "part.h5", progress=False)
    resumed = gf.resume(tmp_path / "part.h5")
    assert resumed.scene.rule == scene.rule
    resumed.run(strain=2, progress=False)
    for field in ("positions", "velocities", "angles", "angular_velocities"):
        np.testing.assert_array_equal(getattr(resumed.state, field),
                                      getattr(whole.state, field))
