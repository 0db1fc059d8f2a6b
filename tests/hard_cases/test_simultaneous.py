"""Three and more bodies colliding at the same instant (EventDriven)."""

import pytest

import granflow as gf  # noqa: F401 (used by the parametrised shape expressions)
from hard_case_helpers import run_isolated

CODE = """
import math, numpy as np, granflow as gf
from granflow.testing import find_overlaps
shape = {shape}
scene = gf.Scene(shape, gf.NormalRestitution({e}), gf.Periodic())
k = {k}
c = np.array([10.0, 10.0])
ang = 2 * math.pi * np.arange(k) / k
u = np.column_stack([np.cos(ang), np.sin(ang)])
pos = np.vstack([c, c + 3.0 * u])
vel = np.vstack([[0.0, 0.0], -u])
n = k + 1
st = gf.State(pos, vel, np.zeros(n), np.zeros(n), [20.0, 20.0])
sim = gf.Simulation(scene, st)
p0 = sim.state.velocities.sum(axis=0)
e0 = sum(sim.state.kinetic_energy(shape))
log = sim.advance(6.0)
st = sim.state
print("COLLISIONS", len(log))
print("DP", float(np.abs(st.velocities.sum(axis=0) - p0).max()))
print("DE", abs(sum(st.kinetic_energy(shape)) - e0) / e0)
print("OVERLAPS", len(find_overlaps(scene, st)))
print("TIMES", float(log.time.min()), float(log.time.max()))
"""


def _parse(out):
    vals = {}
    for line in out.splitlines():
        key, *rest = line.split()
        vals[key] = [float(x) for x in rest]
    return vals


@pytest.mark.parametrize("k", [2, 3, 4, 6])
@pytest.mark.parametrize("shape", ["gf.Disk()", "gf.FusedDisks.dumbbell(0.5)"],
                         ids=["disk", "dumbbell"])
def test_symmetric_star(k, shape):
    """k bodies converge on a resting central one from k symmetric directions, all
    arriving at t = 2 (to rounding). Could go wrong: the event order of the equal times
    loops (the same contacts re-predicted at the same instant), a later contact is lost
    (overlap), or momentum leaks. In a subprocess with a timeout (a hang in compiled
    code cannot be interrupted otherwise): it finishes, conserves momentum and energy
    (e = 1) to rounding and leaves no overlap."""
    out = _parse(run_isolated(CODE.format(shape=shape, e=1.0, k=k), timeout=200))
    assert out["COLLISIONS"][0] >= k
    assert out["DP"][0] < 1e-12
    assert out["DE"][0] < 1e-12
    assert out["OVERLAPS"][0] == 0
    # first contact along x (all bodies at angle 0): the centres close from 3 to the
    # contact distance along x, 2 bounding radii, at speed 1
    reach = 2 * eval(shape).bounding_radius  # noqa: S307 (the parametrised expression)
    assert abs(out["TIMES"][0] - (3.0 - reach)) < 1e-9


def test_symmetric_star_inelastic():
    """The same with e = 0.5 and 6 bodies: the cluster's sequence of near-simultaneous
    inelastic collisions must terminate (no collapse here: e > 0.072) without overlap."""
    out = _parse(run_isolated(CODE.format(shape="gf.Disk()", e=0.5, k=6), timeout=200))
    assert out["DP"][0] < 1e-12 and out["OVERLAPS"][0] == 0
