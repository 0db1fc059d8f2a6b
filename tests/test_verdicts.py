"""Verdicts a user reads: steady or not, trending series, which target is unmet and why,
results that apply to the scene, and custom observables reachable by name."""

import math
import warnings

import h5py
import numpy as np
import pytest

import granflow as gf
from granflow import equilibration, statistics
from granflow.observables.base import Observable
from granflow.stopping import target_status


def ar1(rng, n, phi, burn=200):
    e = rng.normal(size=n + burn)
    x = np.empty(n + burn)
    x[0] = e[0]
    for i in range(1, n + burn):
        x[i] = phi * x[i - 1] + e[i]
    return x[burn:]


def test_trend_test_rarely_flags_stationary_series_and_catches_drifts():
    rng = np.random.default_rng(5)
    reps = 300
    # AR(1) with tau = (1 + phi) / (1 - phi) = 19 over 1000 samples (52 tau): the
    # measured false-alarm rate is 0.13 %, so 6 or more of 300 has probability ~1e-5
    flagged = sum(statistics.trend(ar1(rng, 1000, 0.9))[1] for _ in range(reps))
    assert flagged <= 5
    # the same series plus a ramp whose halves differ by 10 standard errors of a half's
    # mean (sd 2.3 sqrt(tau / 500) = 0.44), so that z ~ 10 / sqrt(2) = 7 > 4
    caught = 0
    for _ in range(100):
        x = ar1(rng, 1000, 0.9)
        caught += statistics.trend(x + np.linspace(0.0, 2 * 10 * 0.44, 1000))[1]
    assert caught >= 95
    # a noiseless ramp and a constant
    assert statistics.trend(np.linspace(0, 1, 200))[1]
    assert statistics.trend(np.ones(200)) == (0.0, False)
    # too short to tell
    assert statistics.trend(np.arange(10.0)) == (pytest.approx(math.nan, nan_ok=True), False)


def test_estimates_of_a_rising_series_are_flagged_and_not_trusted():
    x = np.linspace(100.0, 900.0, 400) + np.random.default_rng(1).normal(size=400)
    est = statistics.mean_with_error(x, cut=0)
    assert est.trending and not est.trusted
    g = statistics.function_of_means(lambda a: 2 * a, [x], cut=0)
    assert g.trending
    flat = statistics.mean_with_error(np.random.default_rng(2).normal(size=400), cut=0)
    assert not flat.trending and flat.trusted


def test_verdict_does_not_call_a_heating_series_steady():
    rng = np.random.default_rng(3)
    k = np.arange(400)
    heating = 188 + 2 * k + rng.normal(scale=5, size=400)   # steady growth, no transient
    s = 0.2 + rng.normal(scale=0.01, size=400)
    steady, _, _ = equilibration.verdict(heating, s, 40.0, 0.1)
    assert steady is None                                     # go on, not steady
    steady, _, why = equilibration.verdict(heating, s, equilibration.EQUILIBRATE_CAP, 0.1)
    assert steady is False and why.startswith("no steady state") and "T " in why
    # a slow drift, 4 noise sd over the run, that MSER alone does not cut away
    slow = 188 + 0.05 * k + rng.normal(scale=5, size=400)
    cut = statistics.steady_state_start(slow)
    steady, _, why = equilibration.verdict(slow, s, 40.0, 0.1)
    assert steady is None
    if cut <= len(slow) / 3:
        assert statistics.trend(slow[cut:])[1]
    flat = 500 + rng.normal(scale=5, size=400)
    assert equilibration.verdict(flat, s, 40.0, 0.1)[0] is True


def small_disks(e, boundary, n=40, phi=0.3):
    scene = gf.Scene(gf.Disk(), gf.NormalRestitution(e), boundary)
    return gf.Simulation(scene, gf.initial_state(scene, n=n, area_fraction=phi, seed=2))


def test_a_sheared_elastic_scene_is_said_to_have_no_steady_state_and_its_T_drifts():
    sim = small_disks(1.0, gf.LeesEdwards(1.0))
    assert equilibration.steady_state_possible(sim.scene)[0] is False
    with pytest.warns(gf.NoSteadyStateWarning, match="heats without bound"):
        res = sim.run(strain=20, sample_every=0.1, progress=False)
    assert res.info["steady"] is False
    assert "heats without bound" in res.info["steady_note"]
    assert res.info["equilibrate_strain"] == 0.0             # no search for a steady state
    assert res["T"].trending
    assert "still drifting" in res.table().split("\nT ")[1].split("\n")[0]
    assert equilibration.steady_state_possible(small_disks(0.8, gf.Periodic()).scene)[0] \
        is False
    assert equilibration.steady_state_possible(small_disks(1.0, gf.Periodic()).scene)[0]


def test_a_steady_sheared_run_is_not_flagged_and_gives_no_warning():
    sim = small_disks(0.7, gf.LeesEdwards(1.0), n=60)
    with warnings.catch_warnings():
        warnings.simplefilter("error", gf.NoSteadyStateWarning)
        res = sim.run(strain=30, sample_every=0.1, progress=False)
    assert res.info["steady"] is True and res.info["steady_note"] == ""
    # T and p of a steady run: a false trend alarm has probability ~1e-3 each
    assert not res["T"].trending and not res["p"].trending
    # disks: no order parameter, no spin, no rotational temperature
    for name in ("S", "theta_p", "Q_xx", "Tw", "Tw_over_T", "omega_mean", "skewness_w"):
        assert name not in res
    with pytest.raises(gf.ParameterError, match="does not apply"):
        small_disks(0.7, gf.LeesEdwards(1.0)).run(
            strain=1, progress=False, observables=[gf.observables.OrientationalOrder()])


def est(value, error, converged=True, trending=False):
    return statistics.Estimate(value, error, 100, 0, math.nan, converged, trending)


def test_target_status_says_why_a_target_is_not_met():
    units = {"S": "1", "T": "m D^2 / tau^2"}
    targets = {"S": 0.005, "T": 0.01}
    ok = target_status(targets, {"S": est(0.2, 0.004), "T": est(3.0, 0.02)}, units)
    assert ok == {"S": "", "T": ""}
    why = target_status(targets, {"S": est(0.2, 0.004, converged=False),
                                  "T": est(3.0, 0.06)}, units)
    assert "lower bound" in why["S"] and "no plateau" in why["S"]
    assert why["T"] == "error 2% > target 1%"
    drift = target_status(targets, {"S": est(0.2, 0.001, trending=True)}, units)
    assert "drifting" in drift["S"] and drift["T"] == "not measured yet"


def test_the_run_reports_the_unmet_target_and_its_reason():
    sim = small_disks(0.7, gf.LeesEdwards(1.0), n=60)
    res = sim.run(strain=3, sample_every=0.1, progress=False,
                  target_error={"T": 1e-6})
    assert res.info["stopped_by"] == "strain" and res.info["target_met"] is False
    assert "T" in res.info["target_unmet"]
    assert res.info["target_unmet"]["T"]                     # a reason, in words


class AbsVy(Observable):
    """<|v_y|> per snapshot (a user's observable)."""

    name = "abs_vy"
    needs = "snapshots"
    units = {"abs_vy": "D / tau"}

    def sample(self, state):
        super().sample(state)
        self._record(abs_vy=float(np.mean(np.abs(state.velocities[:, 1]))),
                     max_vy=float(np.max(np.abs(state.velocities[:, 1]))))


def test_a_custom_observable_is_reachable_by_name_and_can_be_a_target(tmp_path):
    sim = small_disks(0.7, gf.LeesEdwards(1.0), n=60)
    obs = gf.observables.paper(sim.scene) + [AbsVy()]
    res = sim.run(strain=4, sample_every=0.1, progress=False, observables=obs,
                  target_error={"abs_vy": 0.5}, out=tmp_path / "r.h5")
    assert res["abs_vy"].value > 0 and res.units["abs_vy"] == "D / tau"
    assert res["abs_vy.max_vy"].value >= res["abs_vy"].value
    assert "abs_vy" in res.summary() and "abs_vy.max_vy" in res.table()
    assert res.info["target_met"] in (True, False)
    assert gf.load(tmp_path / "r.h5")["abs_vy"].value == res["abs_vy"].value
    with pytest.raises(gf.ParameterError, match="does not measure"):
        small_disks(0.7, gf.LeesEdwards(1.0)).run(
            strain=1, progress=False, target_error={"abs_vz": 0.1},
            observables=[AbsVy()])


def test_messages_fit_the_scene():
    disks = gf.Scene(gf.Disk(), gf.NormalRestitution(0.8), gf.LeesEdwards(1.0))
    with pytest.raises(gf.ParameterError, match="disks reach about 0.85") as err:
        gf.initial_state(disks, n=216, area_fraction=0.9, seed=1)
    assert "dumbbell" not in str(err.value)
    sim = gf.Simulation(disks, gf.initial_state(disks, n=40, area_fraction=0.3, seed=1))
    with pytest.raises(gf.ParameterError, match="is a folder"):
        sim.run(strain=1, out=".", progress=False)
    with pytest.raises(gf.ParameterError, match="seed must be an integer >= 0"):
        sim.run(strain=1, seed=-1, progress=False)


def test_the_seed_is_recorded_and_info_is_printed_rounded(tmp_path):
    disks = gf.Scene(gf.Disk(), gf.NormalRestitution(0.8), gf.LeesEdwards(1.0))
    sim = gf.Simulation(disks, gf.initial_state(disks, n=40, area_fraction=0.3, seed=7))
    res = sim.run(strain=1.3, equilibrate=0.7, seed=7, progress=False, out=tmp_path / "r.h5")
    with h5py.File(tmp_path / "r.h5") as f:
        assert int(f.attrs["seed"]) == 7
    line = [x for x in res.table().splitlines() if x.startswith("time ")][0]
    assert line.split()[1] == f"{res.info['time']:.6g}"
    assert gf.resume(tmp_path / "r.h5").run(strain=1.5, progress=False)
    with h5py.File(tmp_path / "r.h5") as f:
        assert int(f.attrs["seed"]) == 7                  # kept when the run continues


def test_bodies_without_orientation_start_without_spin():
    """dumbbell(0) is a disk that may rotate, but no smooth collision changes its spin:
    a thermal spin would stay for ever as a meaningless rotational energy."""
    scene = gf.Scene(gf.FusedDisks.dumbbell(0.0), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, n=40, area_fraction=0.3, seed=1)
    assert not scene.shape.oriented and np.all(state.angular_velocities == 0.0)
    oriented = gf.Scene(gf.FusedDisks.dumbbell(0.5), gf.NormalRestitution(0.8),
                        gf.LeesEdwards(1.0))
    assert np.std(gf.initial_state(oriented, n=40, area_fraction=0.3,
                                   seed=1).angular_velocities) > 0.5
