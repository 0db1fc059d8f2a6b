"""Trajectories bit for bit: fixed seeds of each component combination give exactly the
collision logs stored in ``tests/data/trajectories.npz``.

An engine refactor that changes nothing of the physics keeps every collision's time,
pair, impulse and energy lost to the last bit. A change that is meant to alter
trajectories (a new root-finding order, say) regenerates the file on purpose, with
``python tests/test_trajectories.py``, and says why in its commit.
"""

import os
import sys

import numpy as np
import pytest

import granflow as gf

DATA = os.path.join(os.path.dirname(__file__), "data", "trajectories.npz")
FIELDS = ("time", "i", "j", "impulse", "separation", "contact", "energy_lost")

SHAPES = {"disk": lambda: gf.Disk(1.0), "dumbbell1": lambda: gf.FusedDisks.dumbbell(1.0),
          "dumbbell05": lambda: gf.FusedDisks.dumbbell(0.5),
          "trimer": lambda: gf.FusedDisks([[-0.6, 0.0], [0.0, 0.0], [0.6, 0.0]])}
RULES = {"e08": lambda: gf.NormalRestitution(0.8), "e1": lambda: gf.NormalRestitution(1.0),
         "tc": lambda: gf.TCModel(gf.NormalRestitution(0.7), 1e-4)}
BOUNDARIES = {"periodic": gf.Periodic, "sheared": lambda: gf.LeesEdwards(1.0)}
INTEGRATORS = {"event": gf.EventDriven, "retro": lambda: gf.Retrospective(0.01)}

# (shape, rule, boundary, integrator, n, area fraction, duration)
CASES = [(s, r, b, "event", 40, 0.4, 2.0) for s in SHAPES for r in RULES for b in BOUNDARIES]
CASES += [(s, "e08", b, "retro", 40, 0.4, 1.0) for s in ("disk", "dumbbell1")
          for b in BOUNDARIES]
CASES += [("disk", "e08", "sheared", "event", 50_000, 0.5, 0.1)]   # the prefetching loop


def key(case):
    return "-".join(str(x) for x in case[:5])


def trajectory(case):
    shape, rule, boundary, integrator, n, phi, duration = case
    scene = gf.Scene(SHAPES[shape](), RULES[rule](), BOUNDARIES[boundary]())
    state = gf.initial_state(scene, n, phi, seed=11)
    sim = gf.Simulation(scene, state, integrator=INTEGRATORS[integrator]())
    log = sim.advance(duration)
    final = sim.state
    out = {f: np.asarray(getattr(log, f)) for f in FIELDS}
    for name in ("positions", "velocities", "angles", "angular_velocities"):
        out[name] = np.asarray(getattr(final, name))[:200]   # the big case: a sample
    return out


@pytest.mark.parametrize("case", CASES, ids=key)
def test_trajectory_is_bit_for_bit_the_stored_one(case):
    stored = np.load(DATA)
    now = trajectory(case)
    assert len(now["time"]) > 20, "too few collisions to say anything"
    for name, value in now.items():
        ref = stored[f"{key(case)}/{name}"]
        assert value.shape == ref.shape, (name, value.shape, ref.shape)
        assert np.array_equal(value, ref), (
            f"{name} differs from the stored trajectory: first at "
            f"{np.argwhere(value != ref)[0]}; max |diff| {np.max(np.abs(value - ref))}")


if __name__ == "__main__":
    data = {f"{key(c)}/{k}": v for c in CASES for k, v in trajectory(c).items()}
    np.savez_compressed(DATA, **data)
    print(f"wrote {len(CASES)} trajectories to {DATA}", file=sys.stderr)
