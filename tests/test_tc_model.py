"""The TC model (Luding & McNamara 1998): elastic within the contact time, else the rule."""

import numpy as np
import pytest

import granflow as gf
from granflow.rules.normal_restitution import normal_restitution_impulse
from granflow.rules.tc_model import tc_impulse

# a head-on contact of two unit disks: n = x, arms along n, approach speed 2
CONTACT = (1.0, 1.0, 8.0, 8.0, 1.0, 0.0, -0.5, 0.0, 0.5, 0.0, -2.0, 0.0)


@pytest.mark.parametrize("since, elastic", [(1e-7, True), (2e-6, False), (np.inf, False)])
def test_impulse_is_elastic_only_within_the_contact_time(since, elastic):
    rule = gf.TCModel(gf.NormalRestitution(0.6), contact_time=1e-6)
    px, py = tc_impulse(rule.params(), *CONTACT, since, np.inf)
    e = 1.0 if elastic else 0.6
    ex, ey = normal_restitution_impulse(np.array([e]), *CONTACT, np.inf, np.inf)
    # the same arithmetic on the same numbers: equal to the last bit
    assert (px, py) == (ex, ey)
    # either body's recent collision is enough
    assert tc_impulse(rule.params(), *CONTACT, np.inf, since) == (px, py)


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
    log = sim.advance(3.0)
    assert 3 <= len(log) < 50
    final = sim.state
    assert np.all(np.isfinite(final.velocities))
    # momentum: the total is zero and collisions conserve it to rounding
    np.testing.assert_allclose(final.velocities.sum(axis=0), 0.0, atol=1e-14)
    assert gf.testing.find_overlaps(scene, final) == []
