"""Grazing contacts and bodies exactly touching at t = 0 (EventDriven)."""

import math

import numpy as np
import pytest

import granflow as gf
from granflow.testing import find_overlaps

from hard_case_helpers import energy, scene


def _two(shape, pos_b, vel_a, vel_b=(0.0, 0.0), box=(20.0, 20.0), angles=(0.0, 0.0),
         spins=(0.0, 0.0)):
    return gf.State([[5.0, 10.0], pos_b], [vel_a, vel_b], list(angles), list(spins),
                    list(box))


@pytest.mark.parametrize("offset, hits", [(-1e-9, True), (-1e-12, True), (1e-9, False),
                                          (1e-12, False)])
def test_grazing_disks(offset, hits):
    """Impact parameter b = D + offset. Could go wrong: a near-tangent contact is
    missed, executed twice, or leaves an overlap (the normal speed is ~sqrt(2 |offset|)
    of the speed). It must collide exactly once iff b < D (the approach threshold of
    1e-10 x speed only drops contacts with b within ~1e-20 D of D), conserve energy,
    and leave no overlap."""
    b = 1.0 + offset
    sc = scene(gf.Disk())
    st = _two(gf.Disk(), [10.0, 10.0 + b], [1.0, 0.0])
    sim = gf.Simulation(sc, st)
    e0 = energy(sc, sim.state)
    log = sim.advance(12.0)
    assert len(log) == (1 if hits else 0)
    assert abs(energy(sc, sim.state) - e0) <= 1e-14 * e0
    assert find_overlaps(sc, sim.state, tol=1e-12) == []
    if hits:
        # the exchanged momentum is tiny but along the (vertical) normal
        assert abs(log.impulse[0, 0]) < 1e-3 and log.impulse[0, 1] < 0.0


def test_grazing_dumbbells_tip_to_tip():
    """A dumbbell (L/D = 1, vertical) sliding past another with their tips' surfaces
    1e-9 apart, and one 1e-9 overlapping the path: could go wrong at the waist/tip where
    two disk pairs are nearly tangent at once. Exactly one contact in the second case,
    none in the first; no overlap; energy conserved."""
    shape = gf.FusedDisks.dumbbell(1.0)
    sc = scene(shape)
    for offset, expect in ((1e-9, 0), (-1e-9, 1)):
        # a's top disk centre at y = 10 + 0.5, b's bottom disk centre at 10 + 0.5 + D + off
        st = _two(shape, [12.0, 10.0 + 2.0 + offset], [1.0, 0.0],
                  angles=(math.pi / 2, math.pi / 2))
        sim = gf.Simulation(sc, st)
        e0 = energy(sc, sim.state)
        log = sim.advance(10.0)
        assert len(log) == expect, offset
        assert abs(energy(sc, sim.state) - e0) <= 1e-13 * e0
        assert find_overlaps(sc, sim.state, tol=1e-12) == []


@pytest.mark.parametrize("shape", [gf.Disk(), gf.FusedDisks.dumbbell(1.0)],
                         ids=["disk", "dumbbell"])
@pytest.mark.parametrize("approach", [True, False], ids=["approaching", "receding"])
def test_touching_at_time_zero(shape, approach):
    """Bodies exactly touching at t = 0 (aligned along x at centre distance 2 bounding
    radii: D for disks, L + D for dumbbells). Could go wrong:
    an approaching pair is not collided (it would pass into overlap), or a receding one
    is collided (it would be pulled back), or the contact re-predicted at the same
    instant forever (a hang). Approaching: one collision at t = 0 that reverses the
    normal velocity; receding: none."""
    sc = scene(shape)
    v = 1.0 if approach else -1.0
    d = 2.0 * shape.bounding_radius
    st = gf.State([[5.0, 10.0], [5.0 + d, 10.0]], [[v, 0.0], [-v, 0.0]], [0.0, 0.0],
                  [0.0, 0.0], [20.0, 20.0])
    sim = gf.Simulation(sc, st)
    log = sim.advance(3.0)
    assert len(log) == (1 if approach else 0)
    if approach:
        assert log.time[0] == 0.0
    vel = sim.state.velocities
    assert np.allclose(vel, [[-1.0, 0.0], [1.0, 0.0]], atol=1e-12)
    assert find_overlaps(sc, sim.state, tol=1e-12) == []
