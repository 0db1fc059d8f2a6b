"""The TC model (Luding & McNamara 1998): elastic within the contact time, else the rule."""

import math

import numpy as np
import pytest

import granflow as gf
from granflow.testing import check_logged_restitution, check_rule_conservation, since_previous

E = 0.6
CONTACT_TIME = 1e-6


def _hand_collision(rule, inv_ma, inv_mb, inv_ia, inv_ib, n, ca, cb, g, since_a, since_b):
    """The rule's kernel impulse applied by hand: returns (n . g', P). g' = (v_a' + w_a'
    x ca) - (v_b' + w_b' x cb) with v_a' = v_a + P / m_a, w_a' = w_a + (ca x P) / I_a and
    -P on b, so g' - g = P (1/m_a + 1/m_b) + (ca x P) / I_a z x ca + (cb x P) / I_b z x cb."""
    px, py = rule.kernels().impulse(rule.params(), inv_ma, inv_mb, inv_ia, inv_ib, n[0],
                                    n[1], ca[0], ca[1], cb[0], cb[1], g[0], g[1],
                                    since_a, since_b)
    ta = ca[0] * py - ca[1] * px
    tb = cb[0] * py - cb[1] * px
    gx = g[0] + px * (inv_ma + inv_mb) - ta * inv_ia * ca[1] - tb * inv_ib * cb[1]
    gy = g[1] + py * (inv_ma + inv_mb) + ta * inv_ia * ca[0] + tb * inv_ib * cb[0]
    return gx * n[0] + gy * n[1], np.array([px, py])


# (since_a, since_b, elastic): a collision is elastic iff either body collided less
# than the contact time ago (strictly less: at exactly the contact time it is not)
HISTORIES = [(1e-7, math.inf, True), (math.inf, 1e-7, True), (1e-7, 5e-7, True),
             (math.nextafter(CONTACT_TIME, 0.0), math.inf, True),
             (CONTACT_TIME, math.inf, False), (2e-6, math.inf, False),
             (math.inf, 2e-6, False), (2e-6, 3.0, False), (math.inf, math.inf, False)]


@pytest.mark.parametrize("since_a, since_b, elastic", HISTORIES)
def test_restitution_is_one_within_the_contact_time_and_e_after(since_a, since_b, elastic):
    """n . g' = -n . g (elastic) if min(since_a, since_b) < contact_time, else
    n . g' = -e n . g, on a head-on contact of two unit disks (n = x, arms along n,
    approach speed 2: by hand J = (1 + e) 2 / 2, so P = (1.6, 0) or (2, 0)) and on
    off-centre contacts of spinning bodies; g' is computed here from the impulse,
    independently of the rule's code. Tolerance: n . g' sums terms of size |g| ~ 2-10,
    each rounded a few times: 1e-13."""
    rule = gf.TCModel(gf.NormalRestitution(E), contact_time=CONTACT_TIME)
    e = 1.0 if elastic else E
    gn1, p = _hand_collision(rule, 1.0, 1.0, 8.0, 8.0, (1.0, 0.0), (-0.5, 0.0), (0.5, 0.0),
                             (-2.0, 0.0), since_a, since_b)
    assert p == pytest.approx([1.0 + e, 0.0], abs=1e-15)
    assert gn1 == pytest.approx(2.0 * e, abs=1e-13)
    rng = np.random.default_rng(7)
    for _ in range(50):
        phi = rng.uniform(-math.pi, math.pi)
        n = np.array([math.cos(phi), math.sin(phi)])
        ca, cb = rng.uniform(-1.0, 1.0, 2), rng.uniform(-1.0, 1.0, 2)
        g = rng.normal(0.0, 2.0, 2)
        if g @ n > 0.0:
            g = -g
        inv = rng.uniform(0.2, 5.0, 4)
        gn1, p = _hand_collision(rule, *inv, n, ca, cb, g, since_a, since_b)
        assert gn1 == pytest.approx(-e * float(g @ n), abs=1e-13 * (1.0 + np.abs(g).sum()))
        assert abs(p[0] * n[1] - p[1] * n[0]) <= 1e-14 * np.hypot(*p)  # along n


def test_contract_kit_checks_both_branches():
    """check_rule_conservation draws times since the previous collisions on both sides
    of the contact time and checks the declared law (1 inside, e outside)."""
    rule = gf.TCModel(gf.NormalRestitution(E), contact_time=CONTACT_TIME)
    assert rule.normal_restitution(-1.0, 1e-7, math.inf) == 1.0
    assert rule.normal_restitution(-1.0, math.inf, CONTACT_TIME) == E
    for shape in (gf.Disk(), gf.FusedDisks.dumbbell(0.7)):
        check_rule_conservation(rule, shape, examples=100)


def test_parameters_are_checked():
    with pytest.raises(gf.ParameterError, match="contact_time"):
        gf.TCModel(gf.NormalRestitution(0.6), contact_time=0.0)
    with pytest.raises(gf.ParameterError, match="NormalRestitution"):
        gf.TCModel(gf.Periodic(), contact_time=1e-6)


def test_three_disks_that_collapse_run_through_with_the_tc_model():
    """e = 0.02 < 7 - 4 sqrt(3): plain restitution collapses (tests/test_errors.py); with
    the TC model the repeated collisions turn elastic and the run goes on, overlap-free."""
    scene = gf.Scene(gf.Disk(), gf.TCModel(gf.NormalRestitution(0.02), 1e-3),
                     gf.Periodic())
    state = gf.State([[2.0, 5.0], [3.3, 5.0], [5.0, 5.0]],
                     [[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0]], np.zeros(3), np.zeros(3),
                     [10.0, 10.0])
    sim = gf.Simulation(scene, state)
    e0 = float(sum(state.kinetic_energy(scene.shape)))
    log = sim.advance(3.0)
    assert 3 <= len(log) < 50
    final = sim.state
    assert np.all(np.isfinite(final.velocities))
    # momentum: the total is zero and collisions conserve it to rounding
    np.testing.assert_allclose(final.velocities.sum(axis=0), 0.0, atol=1e-14)
    assert gf.testing.find_overlaps(scene, final) == []
    # the law on every collision: e = 1 if either disk collided within 1e-3 before
    # (the log holds every collision since the start), else 0.02; contact speeds are
    # below 2 (|v| <= 1 each: the energy only falls)
    si, sj = since_previous(log, 3)
    e = np.where(np.minimum(si, sj) < 1e-3, 1.0, 0.02)
    assert 0 < np.count_nonzero(e == 1.0) < len(log)  # both kinds happened
    law = check_logged_restitution(scene.shape, log, e, speed=2.0)
    # and the kinetic energy of the states fell by what the law predicts (three
    # disks: rounding of a few EPS e0 per collision)
    e1 = float(sum(final.kinetic_energy(scene.shape)))
    assert abs((e0 - e1) - law.sum()) <= 1e-14 * len(log) * e0
    assert e0 - e1 > 0.5 * e0
