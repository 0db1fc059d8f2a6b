"""granflow.observables: each observable on hand-built states and logs with known
answers, the HDF5 output, the power-law fits, and one run of the real engine.

Exact answers are compared to rounding (rel 1e-12); random inputs use fixed seeds and
bounds derived from the sampling distribution (stated at each assertion).
"""

import math

import h5py
import numpy as np
import pytest

import granflow as gf
import granflow.observables as obs
from granflow.observables import collisional, kinematics


def sheared_scene(e=0.8, shape=None, rate=1.0):
    shape = gf.FusedDisks.dumbbell(1.0) if shape is None else shape
    boundary = gf.LeesEdwards(rate) if rate else gf.Periodic()
    return gf.Scene(shape, gf.NormalRestitution(e), boundary)


def make_state(positions, velocities=None, angles=None, omegas=None, box=(20.0, 20.0),
               time=0.0):
    n = len(positions)
    return gf.State(positions,
                    np.zeros((n, 2)) if velocities is None else velocities,
                    np.zeros(n) if angles is None else angles,
                    np.zeros(n) if omegas is None else omegas, box, time)


def make_log(times, i, j, impulse, separation, energy_lost=None, contact=None):
    k = len(times)
    return gf.CollisionLog(
        np.asarray(times, float), np.asarray(i, np.int64), np.asarray(j, np.int64),
        np.asarray(impulse, float).reshape(k, 2), np.asarray(separation, float).reshape(k, 2),
        np.zeros((k, 2)) if contact is None else np.asarray(contact, float),
        np.zeros(k) if energy_lost is None else np.asarray(energy_lost, float))


def feed(observable, scene, states, logs=None, duration=1.0):
    """Drive the protocol by hand: start on states[0], then (log, state) per interval."""
    observable.start(scene, states[0])
    for k, state in enumerate(states[1:]):
        if observable.needs != "snapshots":
            observable.collisions(logs[k] if logs else gf.CollisionLog(), duration)
        if observable.needs != "log":
            observable.sample(state)
    return observable


def fluctuation_field(rng, y, ly, slabs, scale=1.0):
    """Random values with exactly zero mean in every slab, and the slab index."""
    b = kinematics.slab_index(y, ly, slabs)
    f = rng.normal(scale=scale, size=len(y))
    f -= (np.bincount(b, weights=f, minlength=slabs) / np.bincount(b, minlength=slabs))[b]
    return f, b


# -- orientational order ---------------------------------------------------------------

@pytest.mark.parametrize("angle", [0.3, -1.2, 0.3 + math.pi, 0.5 * math.pi])
def test_aligned_bodies_have_s_one_and_their_angle(angle):
    n = 50
    st = make_state(np.zeros((n, 2)), angles=np.full(n, angle))
    o = feed(obs.OrientationalOrder(), sheared_scene(), [st, st, st])
    r = o.result(cut=0)
    assert r["S"].value == pytest.approx(1.0, abs=1e-12)
    assert r["S"].error == pytest.approx(0.0, abs=1e-12)
    expected = (angle + 0.5 * math.pi) % math.pi - 0.5 * math.pi   # into [-pi/2, pi/2)
    if expected <= -0.5 * math.pi + 1e-12:
        expected += math.pi                                          # (-pi/2, pi/2]
    assert r["theta_p"].value == pytest.approx(expected, abs=1e-12)
    assert -0.5 * math.pi < r["theta_p"].value <= 0.5 * math.pi
    h = o.histograms(cut=0)["P_theta"]
    assert np.sum(h.density * np.diff(h.edges)) == pytest.approx(1.0)
    assert np.count_nonzero(h.density) == 1        # all in the bin of theta mod pi


def test_isotropic_orientations_give_s_of_order_one_over_sqrt_n():
    rng = np.random.default_rng(7)
    n, snaps = 216, 400
    states = [make_state(np.zeros((n, 2)), angles=rng.uniform(0, 2 * math.pi, n))
              for _ in range(snaps + 1)]
    o = feed(obs.OrientationalOrder(), sheared_scene(), states)
    r = o.result(cut=0)
    # one snapshot: N S^2 is exponential (S is Rayleigh with sigma^2 = 1 / (2N)), mean
    # sqrt(pi / (4N)) = 0.060 and sd sqrt((4 - pi) / (4N)) = 0.032; over 400 snapshots
    # the mean of S_snapshot is known to 0.0016: 4 sd is 0.0063.
    assert r["S_snapshot"].value == pytest.approx(math.sqrt(math.pi / (4 * n)), abs=0.0065)
    # S of the averaged Q (400 N = 86400 independent angles): P(S > s) = exp(-400 N s^2),
    # so S > sqrt(ln(1e6) / (400 N)) = 0.0127 happens with probability 1e-6.
    assert r["S"].value < math.sqrt(math.log(1e6) / (snaps * n))
    # P(theta) is flat: each of 36 bins holds ~2400 angles, density 1/pi with rel sd 2 %
    h = o.histograms(cut=0)["P_theta"]
    assert np.all(np.abs(h.density * math.pi - 1.0) < 5 * h.error * math.pi + 1e-12)
    assert np.all(np.abs(h.density * math.pi - 1.0) < 0.12)


def test_order_of_a_von_mises_distribution_and_its_fourier_fit():
    from scipy.special import i0, i1, iv
    rng = np.random.default_rng(3)
    n, snaps, kappa, tp = 300, 100, 1.5, 0.4
    # 2 (theta - tp) ~ von Mises(kappa): <cos 2(theta - tp)> = I1(kappa) / I0(kappa)
    states = [make_state(np.zeros((n, 2)),
                         angles=tp + 0.5 * rng.vonmises(0.0, kappa, n)
                         + math.pi * rng.integers(0, 2, n))      # head-tail flips
              for _ in range(snaps + 1)]
    o = feed(obs.OrientationalOrder(), sheared_scene(), states)
    r = o.result(cut=0)
    s_exact = i1(kappa) / i0(kappa)
    assert abs(r["S"].value - s_exact) < 4 * r["S"].error
    assert abs(r["theta_p"].value - tp) < 4 * r["theta_p"].error
    assert r["S"].error < 0.01                      # 30000 angles: sd ~ 0.004
    h = o.histograms(cut=0)["P_theta"]
    fit = o.fourier_fit(h.centres, cut=0)
    assert np.trapezoid(o.fourier_fit(np.linspace(-math.pi / 2, math.pi / 2, 2001)),
                        dx=math.pi / 2000) == pytest.approx(1.0, rel=1e-6)
    # the exact density is (1/pi) exp(kappa cos 2(theta - tp)) / I0(kappa); the two-term
    # series lacks its harmonics k >= 2, (2/pi) (I_k / I0) cos 2k(theta - tp)
    c = h.centres - tp
    exact = np.exp(kappa * np.cos(2 * c)) / (math.pi * i0(kappa))
    higher = sum(2 / math.pi * iv(k, kappa) / i0(kappa) * np.cos(2 * k * c)
                 for k in range(2, 12))
    # per-bin sd of the density (30000 angles, 36 bins) is <= 0.013 (the reported error);
    # bin averaging of a curve of curvature <= 4 kappa e^kappa p changes it by <= 0.01
    tol = 5 * h.error + 0.015
    assert np.all(np.abs(h.density - exact) < tol)
    assert np.all(np.abs(h.density - fit - higher) < tol + 0.03)   # + fit's S, theta_p error
    assert np.max(np.abs(h.density - fit)) > 0.1     # the harmonics are really there


# -- temperatures ----------------------------------------------------------------------

def test_temperatures_of_a_hand_made_field_remove_the_linear_profile_exactly():
    rng = np.random.default_rng(1)
    n, box, slabs, rate = 400, (20.0, 30.0), 10, 1.7
    shape = gf.FusedDisks.dumbbell(1.0, mass=2.0)
    scene = sheared_scene(shape=shape, rate=rate)
    pos = rng.uniform(0, 1, (n, 2)) * box
    fx, b = fluctuation_field(rng, pos[:, 1], box[1], slabs)
    fy, _ = fluctuation_field(rng, pos[:, 1], box[1], slabs, scale=0.7)
    offsets = rng.normal(size=(slabs, 2))          # slab-wise mean flow on top of shear
    v = np.column_stack([rate * (pos[:, 1] - box[1] / 2) + offsets[b, 0] + fx,
                         offsets[b, 1] + fy])
    h = rng.normal(scale=2.0, size=n)
    w = 0.3 + h - h.mean()
    st = make_state(pos, v, omegas=w, box=box)
    tx, ty, tw = kinematics.temperatures(st, scene, slabs)
    dof = n - slabs                                  # every slab is occupied
    assert tx == pytest.approx(2.0 * np.sum(fx ** 2) / dof, rel=1e-12)
    assert ty == pytest.approx(2.0 * np.sum(fy ** 2) / dof, rel=1e-12)
    assert tw == pytest.approx(shape.moment_of_inertia * np.sum((h - h.mean()) ** 2) / (n - 1),
                               rel=1e-12)
    o = feed(obs.GranularTemperature(slabs=slabs, mean="snapshot"), scene, [st, st])
    r = o.result(cut=0)
    assert r["T"].value == pytest.approx((tx + ty + tw) / 3, rel=1e-12)
    assert r["Tx_over_T"].value == pytest.approx(3 * tx / (tx + ty + tw), rel=1e-9)
    # without the local mean only the imposed profile is removed: the slab offsets heat
    tx0, _, _ = kinematics.temperatures(st, scene, slabs, mean="imposed")
    assert tx0 == pytest.approx(2.0 * np.sum((offsets[b, 0] + fx) ** 2) / n, rel=1e-12)


def test_the_run_mean_keeps_collective_fluctuations_that_snapshot_means_remove():
    """Two snapshots whose slabs move by +o_b and -o_b: the run's mean profile is the
    imposed one (c_b = 0), so the paper's T_x holds o_b^2, which each snapshot's slab
    means would remove; omega' is about the run's mean spin, not each snapshot's."""
    rng = np.random.default_rng(11)
    n, box, slabs, rate = 300, (20.0, 25.0), 10, 1.3
    shape = gf.FusedDisks.dumbbell(0.5, mass=1.5)
    scene = sheared_scene(shape=shape, rate=rate)
    pos = rng.uniform(0, 1, (n, 2)) * box
    fx, b = fluctuation_field(rng, pos[:, 1], box[1], slabs)
    fy, _ = fluctuation_field(rng, pos[:, 1], box[1], slabs, scale=0.5)
    o = rng.normal(size=slabs)
    spin = rng.normal(size=n)
    states = [make_state(pos, np.column_stack([rate * (pos[:, 1] - box[1] / 2)
                                               + sign * o[b] + fx, fy]),
                         omegas=spin + sign * 0.7, box=box) for sign in (1.0, 1.0, -1.0)]
    res = feed(obs.GranularTemperature(slabs=slabs), scene, states).result(cut=0)
    tx = np.mean([1.5 * np.sum((sign * o[b] + fx) ** 2) / n for sign in (1.0, -1.0)])
    assert res["Tx"].value == pytest.approx(tx, rel=1e-12)
    assert res["Ty"].value == pytest.approx(1.5 * np.sum(fy ** 2) / n, rel=1e-12)
    mean_spin = spin.mean()
    tw = np.mean([np.sum((spin + sign * 0.7 - mean_spin) ** 2) for sign in (1.0, -1.0)])
    assert res["Tw"].value == pytest.approx(shape.moment_of_inertia * tw / n, rel=1e-12)
    snap = feed(obs.GranularTemperature(slabs=slabs, mean="snapshot"), scene,
                states).result(cut=0)
    assert snap["Tx"].value == pytest.approx(1.5 * np.sum(fx ** 2) / (n - slabs),
                                              rel=1e-12)
    assert snap["Tx"].value < 0.9 * res["Tx"].value


def test_disks_have_two_degrees_of_freedom():
    rng = np.random.default_rng(2)
    n = 100
    scene = sheared_scene(shape=gf.Disk(), rate=0.0)
    pos = rng.uniform(0, 10, (n, 2))
    st = make_state(pos, rng.normal(size=(n, 2)), omegas=rng.normal(size=n), box=(10, 10))
    o = feed(obs.GranularTemperature(mean="imposed"), scene, [st, st])
    r = o.result(cut=0)
    assert r["T"].value == pytest.approx(0.5 * (r["Tx"].value + r["Ty"].value))
    assert "Tw" not in r and "Tw_over_T" not in r         # disks do not spin
    assert not obs.OrientationalOrder().applies_to(scene)
    assert [type(x).__name__ for x in obs.paper(scene)] == [
        type(x).__name__ for x in obs.paper()
        if type(x).__name__ not in ("OrientationalOrder", "MeanAngularVelocity")]
    d = feed(obs.VelocityDistribution(), scene, [st, st]).result(cut=0)
    assert sorted(d) == ["kurtosis_vx", "kurtosis_vy", "skewness_vx", "skewness_vy"]


def test_velocity_distribution_moments_of_gaussian_and_uniform_fields():
    rng = np.random.default_rng(4)
    n, snaps, box = 500, 40, (30.0, 30.0)
    scene = sheared_scene()

    def states(draw):
        out = []
        for _ in range(snaps + 1):
            pos = rng.uniform(0, 1, (n, 2)) * box
            v = draw((n, 2))
            v[:, 0] += pos[:, 1] - box[1] / 2
            out.append(make_state(pos, v, omegas=draw(n), box=box))
        return out

    g = feed(obs.VelocityDistribution(), scene, states(lambda s: rng.normal(size=s)))
    r = g.result(cut=0)
    total = n * snaps
    for c, name in (("x", "vx"), ("y", "vy"), ("w", "w")):
        # Gaussian: sd of the sample skewness sqrt(6 / N_tot) = 0.017, of the excess
        # kurtosis sqrt(24 / N_tot) = 0.035 (N_tot = 20000); 5 sd bounds
        assert abs(r[f"skewness_{name}"].value) < 5 * math.sqrt(6 / total)
        assert abs(r[f"kurtosis_{name}"].value) < 5 * math.sqrt(24 / total)
        # the error from 40 snapshots is itself uncertain by ~50 % (10 blocks); it must
        # be of the order of sqrt(24 / N_tot), not of one snapshot's sqrt(24 / n) = 0.22
        assert 0.3 * math.sqrt(24 / total) < r[f"kurtosis_{name}"].error < 3 * math.sqrt(24 / total)
        hist = g.histograms(cut=0)[f"f_{c}"]
        pdf = np.exp(-hist.centres ** 2 / 2) / math.sqrt(2 * math.pi)
        assert np.max(np.abs(hist.density - pdf)) < 0.03     # bins of 0.25: sd <= 0.018
    uniform = states(lambda s: rng.uniform(-1, 1, s))
    # uniform: excess kurtosis -1.2 (sd of the estimate ~ sqrt(0.23 / N_tot) = 0.003),
    # about the imposed profile and about the run's means (N_tot values: no shrinkage)
    for mean in ("imposed", "run"):
        ru = feed(obs.VelocityDistribution(mean=mean), scene, uniform).result(cut=0)
        assert ru["kurtosis_vx"].value == pytest.approx(-1.2, abs=0.015)
        assert ru["kurtosis_w"].value == pytest.approx(-1.2, abs=0.015)
    # each snapshot's slab means of ~50 bodies pull a non-Gaussian kurtosis to the
    # Gaussian by ~2 / n_b; omega about each snapshot's mean of N: -1.2 (1 - 2 / N)
    rl = feed(obs.VelocityDistribution(mean="snapshot"), scene, uniform).result(cut=0)
    assert rl["kurtosis_vx"].value == pytest.approx(-1.2 * (1 - 2 * 10 / n), abs=0.015)
    assert rl["kurtosis_w"].value == pytest.approx(-1.2 * (1 - 2 / n), abs=0.015)


# -- log observables -------------------------------------------------------------------

def test_collision_frequency_from_a_synthetic_log():
    n = 10
    st = make_state(np.random.default_rng(0).uniform(0, 20, (n, 2)))
    logs = [make_log(np.linspace(0.1, 1.9, k), np.zeros(k), np.ones(k), np.zeros((k, 2)),
                     np.zeros((k, 2))) for k in (7, 9)]
    o = feed(obs.CollisionFrequency(), sheared_scene(), [st, st, st], logs, duration=2.0)
    np.testing.assert_allclose(o.series()["nu"], [2 * 7 / (n * 2.0), 2 * 9 / (n * 2.0)])
    assert o.result(cut=0)["nu"].value == pytest.approx(0.8)
    np.testing.assert_allclose(o.times(), [2.0, 4.0])


def test_stress_from_a_synthetic_log_and_a_hand_made_state():
    rng = np.random.default_rng(6)
    n, box, slabs, dt = 200, (10.0, 12.0), 10, 0.5
    area = box[0] * box[1]
    scene = sheared_scene()
    pos = rng.uniform(0, 1, (n, 2)) * box
    fx, _ = fluctuation_field(rng, pos[:, 1], box[1], slabs)
    fy, _ = fluctuation_field(rng, pos[:, 1], box[1], slabs)
    v = np.column_stack([pos[:, 1] - box[1] / 2 + fx, fy])
    st = make_state(pos, v, box=box)
    sep = np.array([[1.0, 0.2], [-0.3, 0.9], [0.5, -0.5]])
    imp = np.array([[2.0, 0.1], [-0.4, 1.5], [0.7, -0.9]])
    log = make_log([0.1, 0.2, 0.3], [0, 1, 2], [3, 4, 5], imp, sep, [0.1, 0.2, 0.3])
    o = feed(obs.Stress(slabs=slabs), scene, [st, st], [log], duration=dt)
    r = o.result(cut=0)
    col = {ab: np.sum(sep[:, "xy".index(ab[0])] * imp[:, "xy".index(ab[1])]) / (area * dt)
           for ab in ("xx", "xy", "yx", "yy")}
    # about the run's mean profile (the imposed one here) with N degrees of freedom;
    # about each snapshot's slab means with N - slabs
    snap = feed(obs.Stress(slabs=slabs, mean="snapshot"), scene, [st, st], [log],
                duration=dt).result(cut=0)
    assert snap["P_kin_xx"].value == pytest.approx(np.sum(fx * fx) / (n - slabs) * n / area,
                                                   rel=1e-12)
    f = 1.0 / area
    kin = {"xx": f * np.sum(fx * fx), "xy": f * np.sum(fx * fy), "yy": f * np.sum(fy * fy)}
    for ab in ("xx", "xy", "yx", "yy"):
        assert r[f"P_col_{ab}"].value == pytest.approx(col[ab], rel=1e-12)
        total = col[ab] + kin["xy" if ab == "yx" else ab]
        name = {"xx": "sxx", "yy": "syy"}.get(ab, f"P_{ab}")  # the published P_xx, P_yy
        assert r[name].value == pytest.approx(total, rel=1e-12)
    p = 0.5 * (r["sxx"].value + r["syy"].value)
    assert r["p"].value == pytest.approx(p, rel=1e-9)
    assert r["sxy"].value == pytest.approx(-r["P_xy"].value, rel=1e-9)
    assert r["sxy_over_p"].value == pytest.approx(
        -0.5 * (r["P_xy"].value + r["P_yx"].value) / p, rel=1e-9)
    assert r["N1_over_p"].value == pytest.approx(
        (r["sxx"].value - r["syy"].value) / p, rel=1e-9)
    sxy, syx = -r["P_xy"].value, -r["P_yx"].value
    assert r["antisymmetry"].value == pytest.approx(2 * (sxy - syx) / (sxy + syx), rel=1e-9)
    # the synthetic log is not symmetric: xy and yx differ
    assert abs(col["xy"] - col["yx"]) > 0.1 * abs(col["xy"])


def test_dissipation_and_energy_balance_from_synthetic_data():
    n, box, dt = 20, (10.0, 10.0), 2.0
    area = 100.0
    pos = np.column_stack([np.linspace(0.25, 9.75, n), np.linspace(0.25, 9.75, n)])
    v = np.zeros((n, 2))
    v[:, 0] = pos[:, 1] - 5.0                     # exactly the shear profile: P^k = 0
    st = make_state(pos, v, box=box)
    sep = np.array([[0.1, 1.0], [0.2, -1.0]])
    imp = np.array([[-3.0, 0.5], [1.0, 0.2]])    # r_y J_x = -3 and -1: P^c_yx = -4/(A t)
    loss = np.array([1.5, 2.5])
    log = make_log([0.5, 1.0], [0, 1], [2, 3], imp, sep, loss)
    d = feed(obs.Dissipation(), sheared_scene(), [st, st], [log], duration=dt)
    assert d.result(cut=0)["dissipation"].value == pytest.approx(4.0 / (area * dt))
    e = feed(obs.EnergyBalance(), sheared_scene(), [st, st], [log], duration=dt)
    r = e.result(cut=0)
    assert r["shear_work"].value == pytest.approx(4.0 / (area * dt))
    assert r["energy_balance"].value == pytest.approx(1.0)
    for scene in (sheared_scene(rate=0.0), sheared_scene(e=1.0)):   # undefined: nan
        e = feed(obs.EnergyBalance(), scene, [st, st], [log], duration=dt)
        assert math.isnan(e.result(cut=0)["energy_balance"].value)


def test_heights_at_collisions_replay_the_free_flight_exactly():
    box = (10.0, 10.0)
    pos = np.array([[1.0, 9.0], [2.0, 5.0], [3.0, 1.0]])
    v = np.array([[0.0, 1.0], [0.0, -0.5], [0.0, 0.25]])
    st = make_state(pos, v, box=box, time=10.0)
    mass = 2.0
    # t = 11: 0 and 1 collide, impulse on 0 (0, 4): dv_y(0) = +2, dv_y(1) = -2
    # t = 13: 2 and 0 collide, impulse on 2 (0, -1): dv_y(2) = -0.5, dv_y(0) = +0.5
    log = make_log([11.0, 13.0], [0, 2], [1, 0], [[0, 4.0], [0, -1.0]], np.zeros((2, 2)))
    yi, yj = collisional.heights_at_collisions(st, log, mass)
    y0_11 = 9.0 + 1.0 * 1.0
    y1_11 = 5.0 - 0.5 * 1.0
    y2_13 = 1.0 + 0.25 * 3.0
    y0_13 = 9.0 + 1.0 * 3.0 + 2.0 * 2.0              # sped up by 2 at t = 11
    np.testing.assert_allclose(yi, np.mod([y0_11, y2_13], 10.0), rtol=0, atol=1e-12)
    np.testing.assert_allclose(yj, np.mod([y1_11, y0_13], 10.0), rtol=0, atol=1e-12)
    with pytest.raises(ValueError):                  # a log older than the start state
        collisional.heights_at_collisions(make_state(pos, v, box=box, time=12.0), log, mass)


def test_profiles_sum_to_the_box_values():
    rng = np.random.default_rng(10)
    n, box, slabs, dt = 300, (15.0, 20.0), 10, 1.0
    scene = sheared_scene()
    states, logs = [], []
    for k in range(6):
        pos = rng.uniform(0, 1, (n, 2)) * box
        v = rng.normal(size=(n, 2))
        v[:, 0] += pos[:, 1] - box[1] / 2
        states.append(make_state(pos, v, omegas=rng.normal(size=n), box=box, time=k * dt))
        m = 50
        logs.append(make_log(np.sort(rng.uniform(k * dt, (k + 1) * dt, m)),
                             rng.integers(0, n, m), rng.integers(0, n, m),
                             rng.normal(size=(m, 2)), rng.normal(size=(m, 2))))
    p = feed(obs.Profiles(slabs=slabs), scene, states, logs[:-1], duration=dt)
    s = feed(obs.Stress(slabs=slabs), scene, states, logs[:-1], duration=dt)
    rp = p.result(cut=0)
    area_fraction = n * scene.shape.area / (box[0] * box[1])
    assert rp["area_fraction"].value.mean() == pytest.approx(area_fraction, rel=1e-12)
    np.testing.assert_allclose(rp["y"].value, (np.arange(slabs) + 0.5) * 2.0)
    # collisional part: each collision split over two slabs, so the slab mean is exact
    for ab in ("xx", "xy", "yx", "yy"):
        sp = p.series()[f"c{ab}"].mean(axis=1)
        np.testing.assert_allclose(sp, s.series()[f"col_{ab}"], rtol=1e-12, atol=1e-15)
    # the slabs' temperatures, weighted by their bodies, give the box temperature
    tx_box = feed(obs.GranularTemperature(slabs=slabs), scene, states).result(cut=0)["Tx"]
    bodies = rp["area_fraction"].value * p.slab_area / scene.shape.area
    assert np.sum(rp["T_x"].value * bodies) / n == pytest.approx(tx_box.value, rel=1e-12)
    assert rp["v_x"].value.shape == (slabs,)
    assert np.all(np.isfinite(rp["T"].error))


# -- protocol, output, fits ------------------------------------------------------------

def test_protocol_and_serialisation():
    o = obs.GranularTemperature(slabs=5)
    with pytest.raises(RuntimeError):
        o.sample(make_state(np.zeros((3, 2))))
    o.start(sheared_scene(), make_state(np.zeros((3, 2))))
    with pytest.raises(RuntimeError):
        o.result()                                      # no sample yet
    back = obs.from_dict(o.to_dict())
    assert type(back) is obs.GranularTemperature and back.slabs == 5 and back.mean == "run"
    # run files written before ``mean`` replaced ``local_mean``
    old = obs.from_dict({"type": "GranularTemperature", "slabs": 5, "local_mean": True})
    assert old.mean == "snapshot"
    assert obs.from_dict({"type": "EnergyBalance", "slabs": 10, "local_mean": True})
    with pytest.raises(ValueError, match="mean must be one of"):
        obs.GranularTemperature(mean="median")
    names = [x.name for x in obs.paper()]
    assert len(set(names)) == len(names) == 10
    assert obs.paper()[0] is not obs.paper()[0]         # a fresh list each time
    with pytest.raises(ValueError):
        obs.from_dict({"type": "NoSuchThing"})


class Replay:
    """Stands in for a Simulation in ``observe_interval``: recorded (log, state) pairs."""

    def __init__(self, scene, intervals):
        self.scene, self._intervals, self.state = scene, iter(intervals), None

    def advance(self, duration, record=True):
        log, self.state = next(self._intervals)
        return log


@pytest.mark.parametrize("shape, mean", [(None, "run"), (None, "snapshot"),
                                         (None, "imposed"), (gf.Disk(), "run")])
def test_the_driver_shares_per_sample_work_without_changing_any_value(shape, mean):
    """observe_interval hands one Shared to every observable of a snapshot / a log;
    fed one by one without it (each computing its own), every series, result and
    histogram is the same bit for bit."""
    scene = sheared_scene(shape=shape)
    sim = gf.Simulation(scene, gf.initial_state(scene, 40, 0.5, seed=4))
    sim.advance(2.0, record=False)
    start = sim.state
    intervals = [(sim.advance(0.2), sim.state) for _ in range(25)]

    def fresh():
        return [type(o)(**{**o.parameters(), **({"mean": mean} if "mean" in o.parameters()
                                                else {})}) for o in obs.paper(scene)]

    shared = fresh()
    for o in shared:
        o.start(scene, start)
    replay = Replay(scene, intervals)
    for _ in intervals:
        obs.observe_interval(replay, shared, 0.2)
    alone = [feed(o, scene, [start] + [st for _, st in intervals],
                  [log for log, _ in intervals], 0.2) for o in fresh()]
    for a, b in zip(shared, alone):
        sa, sb = a.series(), b.series()
        assert sa.keys() == sb.keys()
        for k in sa:
            np.testing.assert_array_equal(sa[k], sb[k], err_msg=f"{a.name} {k}")
        ra, rb = a.result(), b.result()
        assert ra.keys() == rb.keys()
        for k in ra:
            np.testing.assert_array_equal(ra[k].value, rb[k].value, err_msg=f"{a.name} {k}")
            np.testing.assert_array_equal(ra[k].error, rb[k].error, err_msg=f"{a.name} {k}")
        for k, h in a.histograms().items():
            np.testing.assert_array_equal(h.density, b.histograms()[k].density)
            np.testing.assert_array_equal(h.error, b.histograms()[k].error)


def test_observables_without_the_shared_keyword_are_driven_as_before():
    """A custom observable (docs/observables.md's kind) and a subclass of a built-in
    whose ``sample`` does not take ``shared`` get the protocol's plain calls."""

    class MeanVy(obs.Observable):
        name = "mean_vy"

        def sample(self, state):
            super().sample(state)
            self._record(mean_vy=float(np.mean(state.velocities[:, 1])))

    class Temperature(obs.GranularTemperature):
        def sample(self, state):
            super().sample(state)

    assert not obs.driver.takes_shared(MeanVy, "sample")
    assert not obs.driver.takes_shared(Temperature, "sample")
    assert obs.driver.takes_shared(obs.GranularTemperature, "sample")
    rng = np.random.default_rng(3)
    states = [make_state(rng.uniform(0, 20, (30, 2)), rng.normal(size=(30, 2)),
                         omegas=rng.normal(size=30), time=k) for k in range(8)]
    scene = sheared_scene()
    driven = [MeanVy(), Temperature(), obs.GranularTemperature()]
    for o in driven:
        o.start(scene, states[0])
    replay = Replay(scene, [(gf.CollisionLog(), st) for st in states[1:]])
    for _ in states[1:]:
        obs.observe_interval(replay, driven, 1.0)
    np.testing.assert_array_equal(driven[0].series()["mean_vy"],
                                  [np.mean(st.velocities[:, 1]) for st in states[1:]])
    for k, v in driven[2].series().items():
        np.testing.assert_array_equal(driven[1].series()[k], v)


def test_shared_slab_sums_serve_lower_powers_from_one_pass():
    rng = np.random.default_rng(8)
    st = make_state(rng.uniform(0, 20, (50, 2)), rng.normal(size=(50, 2)),
                    omegas=rng.normal(size=50))
    scene = sheared_scene()
    shared = obs.shared.Shared(scene, state=st)
    w = kinematics.relative_velocities(st, scene.boundary)
    b = kinematics.slab_index(st.positions[:, 1], 20.0, 7)
    two, four = shared.slab_sums(7, 2), shared.slab_sums(7, 4)
    assert two["wx2"] is four["wx2"]                   # one computation
    direct = kinematics.slab_sums(w, st.angular_velocities, b, 7, 2)
    assert list(two) == list(direct)
    for k in direct:
        np.testing.assert_array_equal(two[k], direct[k])
    np.testing.assert_allclose(four["om3"], np.bincount(b, st.angular_velocities ** 3, 7),
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(four["n"], np.bincount(b, minlength=7))


def test_density_counts_as_numpy_histogram_row_by_row():
    rng = np.random.default_rng(5)
    edges = np.linspace(-2.0, 2.0, 9)
    values = rng.normal(size=(3, 200))
    values[0, :9] = edges                              # on every edge, both ends included
    values[1, :4] = [np.nan, np.inf, -np.inf, 7.0]     # not counted; 7 normalises only
    d = obs.histogram.density(values, edges)
    for row, got in zip(values, d):
        finite = row[np.isfinite(row)]
        counts, _ = np.histogram(finite, bins=edges)
        np.testing.assert_array_equal(got, counts / (len(finite) * np.diff(edges)))
        np.testing.assert_array_equal(obs.histogram.density(row, edges), got)


def test_series_are_rebuilt_after_new_samples_and_are_copies():
    rng = np.random.default_rng(2)
    states = [make_state(rng.uniform(0, 20, (20, 2)), rng.normal(size=(20, 2)), time=k)
              for k in range(5)]
    o = feed(obs.GranularTemperature(), sheared_scene(), states[:3])
    first = o.series()
    first["slab_n"][:] = -1.0                          # a copy: the next call is intact
    assert o.series()["slab_n"].sum() == 2 * 20
    o.sample(states[3])
    assert len(o.series()["slab_n"]) == 3


def test_to_hdf5_writes_series_results_and_units(tmp_path):
    rng = np.random.default_rng(12)
    n = 40
    states = [make_state(rng.uniform(0, 20, (n, 2)), rng.normal(size=(n, 2)),
                         rng.uniform(0, 6, n), rng.normal(size=n), time=k)
              for k in range(30)]
    scene = sheared_scene()
    t = feed(obs.GranularTemperature(), scene, states)
    order = feed(obs.OrientationalOrder(bins=12), scene, states)
    with h5py.File(tmp_path / "o.h5", "w") as f:
        t.to_hdf5(f.create_group("temperature"), cut=3)
        order.to_hdf5(f.create_group("order"), cut=3)
    with h5py.File(tmp_path / "o.h5", "r") as f:
        g = f["temperature"]
        assert g.attrs["observable"] == "GranularTemperature" and g.attrs["slabs"] == 10
        np.testing.assert_array_equal(g["series/T"][()], t.derived_series(3)["T"])
        np.testing.assert_array_equal(g["series/slab_wx2"][()], t.series()["slab_wx2"])
        assert g["series/slab_wx2"].attrs["units"] == "(D / tau)^2"
        assert g["series/T"].attrs["units"] == "m D^2 / tau^2"
        est = t.result(3)["T"]
        assert g["results/T"][()] == est.value
        assert g["results/T"].attrs["error"] == est.error
        assert g["results/T"].attrs["cut"] == 3
        np.testing.assert_array_equal(g["time"][()], np.arange(1, 30))
        assert f["order/histograms/P_theta/density"].shape == (12,)
        assert f["order/results/theta_p"].attrs["units"] == "rad"


def test_power_law_fits_recover_exact_parameters():
    aspects = np.array([0.25, 0.5, 0.75, 1.0])
    fit = obs.fit_aspect(aspects, 0.4 * aspects ** 0.7)
    assert fit.prefactor == pytest.approx(0.4, rel=1e-8)
    assert fit.exponent == pytest.approx(0.7, rel=1e-8)
    assert fit.deviation == pytest.approx(0.0, abs=1e-8)
    e = np.array([0.95, 0.9, 0.8, 0.7, 0.6])
    s = 0.9 * (1 - e ** 2) ** 0.5
    noisy = s * (1 + np.array([0.02, -0.01, 0.03, -0.02, 0.01]))
    fe = obs.fit_restitution(e, noisy)
    assert fe.exponent == pytest.approx(0.5, abs=0.05)
    expected_e = math.sqrt(np.sum((noisy - fe(1 - e ** 2)) ** 2) / np.sum(noisy))   # eq. 3.5
    assert fe.deviation == pytest.approx(expected_e, rel=1e-12)
    assert 0 < fe.deviation < 0.02
    with pytest.raises(ValueError):
        obs.fit_restitution([1.0, 0.9], [0.0, 0.1])      # e = 1: x = 0, no power law


# -- the real engine -------------------------------------------------------------------

@pytest.mark.slow
def test_sheared_dumbbells_satisfy_the_energy_balance():
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, 216, 0.5, seed=1))
    sim.advance(20.0, record=False)                    # warm-up: 20 strain
    # first intervals by hand, to check the height replay against the engine
    start = sim.state
    log = sim.advance(0.5)
    end = sim.state
    yi, yj = collisional.heights_at_collisions(start, log, scene.shape.mass)
    last = {}
    for k in range(len(log)):                          # each body's last collision
        last[log.i[k]] = (log.time[k], yi[k])
        last[log.j[k]] = (log.time[k], yj[k])
    b = np.array(list(last))
    tc, yc = np.array(list(last.values())).T
    replay = np.mod(yc + end.velocities[b, 1] * (end.time - tc), end.box[1])
    diff = np.abs(replay - end.positions[b, 1])
    diff = np.minimum(diff, end.box[1] - diff)
    assert diff.max() < 1e-8                           # rounding over ~10 collisions

    observables = obs.paper()
    obs.observe(sim, observables, duration=60.0, every=0.5)
    res = obs.collect(observables)
    bal = res["energy_balance"]["energy_balance"]
    # the engine satisfies the balance to ~0.2 %; the estimate's own error is ~0.6 %
    assert abs(bal.value - 1.0) < 4.0 * bal.error
    assert abs(bal.value - 1.0) < 0.03
    assert 0.0 < bal.error < 0.03
    st = res["stress"]
    assert st["sxy"].value > 0 and st["P_xy"].value < 0    # the sign convention
    assert abs(st["antisymmetry"].value) < 4 * st["antisymmetry"].error + 0.01
    order = res["order"]
    # dumbbells align between the flow direction and the extensional axis (pi/4)
    assert 0.05 < order["S"].value < 0.6
    assert 0.0 < order["theta_p"].value < math.pi / 4
    w = res["angular_velocity"]["omega_mean"].value
    assert -0.6 < w < 0.0                              # the paper: about -0.5 or weaker
    prof = res["profiles"]
    y = prof["y"].value - end.box[1] / 2
    # the lab-frame velocity profile is the imposed one, v_x = y - ly/2 (range +-13 here),
    # up to a slow box-scale secondary flow: deviations up to 0.54 were seen over 60
    # strain (seed 5), outlasting the run, so the bound is 10 % of the range, not errors
    assert np.max(np.abs(prof["v_x"].value - y)) < 0.1 * end.box[1] / 2
    assert np.polyfit(y, prof["v_x"].value, 1)[0] == pytest.approx(1.0, abs=0.1)
    summary = {f"{name}.{k}": res[name][k] for name, k in [
        ("order", "S"), ("order", "theta_p"), ("temperature", "T"),
        ("collision_frequency", "nu"), ("stress", "p"), ("stress", "sxy_over_p"),
        ("angular_velocity", "omega_mean"), ("energy_balance", "energy_balance")]}
    print("\n" + "\n".join(f"{k} = {v}" for k, v in summary.items()))


@pytest.mark.parametrize("aspect, phi", [(1.0, 0.1), (0.5, 0.5)])
def test_energy_balance_in_steady_shear(aspect, phi):
    """Shear work = collisional dissipation in steady shear (REFERENCES), at a dilute and
    a dense area fraction: the ratio is 1 within 4 of its block errors (a 4-sigma bound
    fails by chance in < 1e-4 of runs) and within 5 %.

    That balance holds for any rule whose recorded losses match its impulses (the
    dissipation Gamma is the log's energy_lost). What ties it to e = 0.8 is the law on
    every logged collision of the measurement: each lost (1 - e)/(1 + e) J^2 K / 2 of
    the impulse J it exchanged (granflow.testing.check_logged_restitution, to rounding),
    so the shear work balances the dissipation the law predicts from the impulses
    alone. (A kernel with (1 + 0.99 e) instead of (1 + e) loses 4.5 % more than that.)"""
    import attrs

    from granflow.observables.base import DISSIPATION
    from granflow.testing import check_logged_restitution

    e = 0.8
    scene = gf.Scene(gf.FusedDisks.dumbbell(aspect), gf.NormalRestitution(e),
                     gf.LeesEdwards(1.0))

    @attrs.define(eq=False, slots=False)
    class LawDissipation(obs.Observable):
        """Gamma_law: the dissipation rate restitution e predicts from each interval's
        impulses, once every collision of the interval is checked against the law."""

        name = "law_dissipation"
        needs = "both"
        units = {"Gamma_law": DISSIPATION}

        def collisions(self, log, duration):
            super().collisions(log, duration)
            st = self.last_state  # at the start of the interval
            # contact speeds: 4 x the largest |v| + R |w| at the interval's start (the
            # steady state's speeds do not double within 0.5 strain), plus the images'
            # velocity jump shear_rate x ly; check_logged_restitution's rounding term
            # J x speed matters only for grazing contacts anyway
            speed = 4.0 * (float(np.hypot(*st.velocities.T).max())
                           + scene.shape.bounding_radius
                           * float(np.abs(st.angular_velocities).max())) + st.box[1]
            law = check_logged_restitution(scene.shape, log, e, speed)
            self._record(Gamma_law=float(law.sum()) / (self.area * duration))

    sim = gf.Simulation(scene, gf.initial_state(scene, 216, phi, seed=2))
    balance, by_law = obs.EnergyBalance(), LawDissipation()
    res = sim.run(strain=60, equilibrate=20, sample_every=0.5, progress=False,
                  observables=[balance, by_law])
    ratio = res["energy_balance"]
    assert np.isfinite(ratio.error) and ratio.error > 0
    assert abs(ratio.value - 1.0) < 4 * ratio.error
    assert abs(ratio.value - 1.0) < 0.05
    # the log's dissipation is the law's in every sample (each a sum of ~1e4 collision
    # losses, each exact to ~1e-13 relative), so the ratio above is also shear work /
    # the law's dissipation
    gamma, gamma_law = balance.series()["dissipation"], by_law.series()["Gamma_law"]
    assert len(gamma) == len(gamma_law) >= 100
    np.testing.assert_allclose(gamma_law, gamma, rtol=1e-10)
