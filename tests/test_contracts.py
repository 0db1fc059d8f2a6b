"""The contract kit (granflow.testing, docs/extending.md): every built-in component runs
its suite, one line each; the kit catches components that break the contract; every
code block of docs/extending.md runs.

The suites' own tolerances are in granflow/testing/suites.py. The broken components
below each break one promise by a margin the suite must see (2 % in an area, a
search window a fifth too short, an e of 1 on one side only, a reversed image
velocity, a result without an error), so a suite that stopped checking would fail
here."""

import math
import pathlib
import pickle
import re

import numba as nb
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granflow as gf
from granflow.boundaries import BoundaryKernels
from granflow.rules import RuleKernels
from granflow.rules.normal_restitution import normal_impulse
from granflow.testing import (BoundaryContract, ObservableContract, RuleContract,
                              ShapeContract)
from granflow.testing.suites import check_against_brute_force, gap_tolerance

# -- the built-ins, one line each --------------------------------------------------


class TestDisk(ShapeContract):
    shape = gf.Disk()


class TestDumbbellHalf(ShapeContract):
    shape = gf.FusedDisks.dumbbell(0.5)


class TestDumbbellOne(ShapeContract):
    shape = gf.FusedDisks.dumbbell(1.0)


class TestNormalRestitution(RuleContract):
    rule = gf.NormalRestitution(0.8)


class TestElasticDisks(RuleContract):
    rule, shape = gf.NormalRestitution(1.0), gf.Disk()


class TestTCModel(RuleContract):
    rule = gf.TCModel(gf.NormalRestitution(0.6), contact_time=1e-4)


class TestPeriodic(BoundaryContract):
    boundary = gf.Periodic()


class TestLeesEdwards(BoundaryContract):
    boundary = gf.LeesEdwards(1.0)


class TestLeesEdwardsBackwards(BoundaryContract):
    boundary = gf.LeesEdwards(-0.5)


class TestTemperature(ObservableContract):
    observable = gf.observables.GranularTemperature()


class TestStress(ObservableContract):
    observable = gf.observables.Stress()


class TestCollisionFrequency(ObservableContract):
    observable = gf.observables.CollisionFrequency()


class TestOrder(ObservableContract):
    observable = gf.observables.OrientationalOrder()


class TestVelocityDistribution(ObservableContract):
    observable = gf.observables.VelocityDistribution()


class TestProfiles(ObservableContract):
    observable = gf.observables.Profiles()


class TestRatios(ObservableContract):
    observable = gf.observables.PaperRatios()


class TestMeanSpin(ObservableContract):
    observable = gf.observables.MeanAngularVelocity()


class TestDissipation(ObservableContract):
    observable = gf.observables.Dissipation()


class TestEnergyBalance(ObservableContract):
    observable = gf.observables.EnergyBalance()


# -- the kit catches broken components -----------------------------------------------


class _BigDisk(gf.Disk):
    """Claims 2 % more area than it has (the Monte Carlo error is 0.3 % of it)."""

    @property
    def area(self):
        return 1.02 * math.pi * self.diameter ** 2 / 4.0


class _HeavyDisk(gf.Disk):
    """Claims 2 % more moment of inertia than a uniform disk has."""

    @property
    def moment_of_inertia(self):
        return 1.02 * self.mass * self.diameter ** 2 / 8.0


class _SmallDisk(gf.Disk):
    """Claims a bounding radius 2 % short."""

    @property
    def bounding_radius(self):
        return 0.49 * self.diameter


class _ShortArm(gf.FusedDisks):
    """A dumbbell whose parameters understate its arm max |o| fivefold: the rotating
    contact search then looks for contacts in too short a window and misses tip
    contacts."""

    def params(self):
        out = super().params()
        out[-3] *= 0.2
        return out


def _suite(base, **attributes):
    return type(f"Broken{base.__name__}", (base,), attributes)()


@pytest.mark.parametrize("shape, test, match", [
    (_BigDisk(), "test_area_against_monte_carlo", "area"),
    (_HeavyDisk(), "test_moment_of_inertia_against_monte_carlo", "moment of inertia"),
    (_SmallDisk(), "test_bounding_radius_bounds_the_body", "beyond R"),
    (_SmallDisk(), "test_bodies_beyond_twice_the_bounding_radius_do_not_touch", "touch"),
    (_ShortArm([[-0.5, 0.0], [0.5, 0.0]]),
     "test_gap_is_zero_at_the_predicted_contact_and_positive_before", "predicted"),
], ids=["area", "inertia", "radius", "radius-gap", "window"])
def test_shape_suite_catches(shape, test, match):
    with pytest.raises(AssertionError, match=match):
        getattr(_suite(ShapeContract, shape=shape), test)()


def test_brute_force_check_catches_a_late_root():
    """The case hypothesis finds for _ShortArm in the brute-force test (shrunk): a tip
    contact the short window reports only once the bodies overlap by 0.24."""
    shape = _ShortArm([[-0.5, 0.0], [0.5, 0.0]])
    a, b = gf.Body([2.0, 0.0], [-1.0, 0.0], 1.0, 1.0), gf.Body([0.0, 0.0], [0.0, 0.0])
    t = gf.time_to_contact(shape, a, shape, b, 1.0)
    with pytest.raises(AssertionError, match="has gap"):
        check_against_brute_force(shape, a, shape, b, 1.0, t, gap_tolerance(2.0))
    good = gf.FusedDisks.dumbbell(1.0)
    check_against_brute_force(good, a, good, b, 1.0, gf.time_to_contact(good, a, good, b, 1.0),
                              gap_tolerance(2.0))


@nb.njit
def _one_sided_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby, gx,
                       gy, since_a, since_b):
    """The TC model reading only a's history: e = 1 if since_a < rp[1], else rp[0]."""
    e = 1.0 if since_a < rp[1] else rp[0]
    return normal_impulse(e, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby,
                          gx, gy)


class _OneSidedTC(gf.TCModel):
    def kernels(self):
        return RuleKernels(_one_sided_impulse)


class _QuietRule(gf.NormalRestitution):
    """Loses energy but tells the engine it does not (which then records no loss)."""

    @property
    def dissipative(self):
        return False


@settings(max_examples=5, deadline=None, database=None)
@given(data=st.data())
def test_rule_suite_catches_a_rule_that_reads_one_body_only(data):
    """The swap check on any contact, with one body's time below the contact time and
    the other's above it (where a one-sided rule shows; random times find such a pair
    in 30 examples only by luck)."""
    one_sided = _suite(RuleContract, rule=_OneSidedTC(gf.NormalRestitution(0.6), 1e-4))
    swap = RuleContract.test_swapping_the_bodies_reverses_the_impulse.hypothesis.inner_test
    with pytest.raises(AssertionError, match="swapped"):
        swap(one_sided, data, 1e-6, 1.0)
    law = RuleContract.test_collision_conserves_and_keeps_its_declared_law.hypothesis
    with pytest.raises(AssertionError, match="declares e"):
        law.inner_test(one_sided, data, np.zeros(2), 1e-6, 1.0)


def test_rule_suite_catches_a_rule_that_hides_its_losses():
    quiet = _suite(RuleContract, rule=_QuietRule(0.7))
    with pytest.raises(AssertionError, match="not dissipative"):
        quiet.test_dissipative_says_whether_energy_is_lost()


@nb.njit
def _reversed_image(bp, lx, ly, offset, ky):
    """Lees-Edwards with the image velocity of the wrong sign."""
    return ky * offset, ky * ly, -ky * bp[0] * ly


class _ReversedLeesEdwards(gf.LeesEdwards):
    def kernels(self):
        return BoundaryKernels(_reversed_image)


def test_boundary_suite_catches():
    broken = _suite(BoundaryContract, boundary=_ReversedLeesEdwards(1.0))
    with pytest.raises(AssertionError, match="velocity"):
        broken.test_images_follow_the_convention()
    with pytest.raises(AssertionError):
        broken.test_wrapping_brings_an_image_back()


class _Unpicklable(gf.observables.GranularTemperature):
    """Keeps a lambda once started (dask could not ship it to a worker)."""

    def start(self, scene, state):
        super().start(scene, state)
        self.scale = lambda x: x


class _NoError(gf.observables.GranularTemperature):
    """Reports T without an error."""

    def result(self, cut="auto"):
        out = super().result(cut)
        out["T"] = gf.statistics.Estimate(out["T"].value, math.nan)
        return out


def test_observable_suite_catches():
    with pytest.raises((pickle.PicklingError, AttributeError), match="lambda"):
        _suite(ObservableContract, observable=_Unpicklable()).test_pickles()
    with pytest.raises(AssertionError, match="T error nan"):
        _suite(ObservableContract, observable=_NoError()).test_results_have_errors()


def test_a_suite_without_its_component_fails_saying_so():
    with pytest.raises(AssertionError, match="set `rule = <your component>`"):
        _suite(RuleContract).test_dissipative_says_whether_energy_is_lost()
    with pytest.raises(AssertionError, match="set `shape = <your component>`"):
        _suite(ShapeContract).test_area_against_monte_carlo()


def test_base_classes_are_not_collected():
    """pytest collects classes named Test*: the bases are not, their subclasses here are."""
    for base in (ShapeContract, RuleContract, BoundaryContract, ObservableContract):
        assert not base.__name__.startswith("Test")
        assert any(issubclass(c, base) for name, c in globals().items()
                   if name.startswith("Test") and isinstance(c, type))


# -- docs/extending.md -----------------------------------------------------------------

PAGE = pathlib.Path(__file__).resolve().parents[1] / "docs" / "extending.md"
CONTRACTS = (ShapeContract, RuleContract, BoundaryContract, ObservableContract)


def _blocks():
    return re.findall(r"^```(\w*)\n(.*?)^```", PAGE.read_text(), re.S | re.M)


def test_every_code_block_of_the_extending_page_runs():
    """Each ```python block runs in one namespace, in page order; every contract class
    the page defines then runs its whole suite (so its examples are real suites that
    pass). The page has no block in another language."""
    blocks = _blocks()
    assert blocks and all(lang == "python" for lang, _ in blocks), \
        [lang for lang, _ in blocks]
    namespace = {"__name__": "extending_page"}
    for _, code in blocks:
        exec(compile(code, str(PAGE), "exec"), namespace)
    suites = [c for c in namespace.values() if isinstance(c, type)
              and issubclass(c, CONTRACTS) and c.__name__.startswith("Test")]
    assert len(suites) >= 2
    for cls in suites:
        for name in dir(cls):
            if name.startswith("test_"):
                getattr(cls(), name)()
