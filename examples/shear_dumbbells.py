"""Shear 216 inelastic dumbbells and print the collision rate and granular temperature.

    python examples/shear_dumbbells.py
    python examples/shear_dumbbells.py --quick    # 40 bodies, strain 2 + 2 (seconds)
"""

import argparse

import numpy as np

import granflow as gf

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--quick", action="store_true", help="a tiny run (seconds), for a test")
args = parser.parse_args()
n, settle, measure = (40, 2.0, 2.0) if args.quick else (216, 20.0, 20.0)

scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                 gf.LeesEdwards(shear_rate=1.0))
state = gf.initial_state(scene, n=n, area_fraction=0.5, seed=1)
sim = gf.Simulation(scene, state)
sim.advance(settle, record=False)        # let the shear flow reach its steady state
log = sim.advance(measure)
final = sim.state
peculiar = final.velocities.copy()
peculiar[:, 0] -= scene.boundary.streaming_velocity(final.positions[:, 1], final.box)
print(f"collision frequency per body: {2 * len(log) / (final.n * measure):.4g}")
print(f"translational temperature:    {0.5 * np.mean(np.sum(peculiar ** 2, axis=1)):.4g}")
print(f"energy lost per unit time:    {log.energy_lost.sum() / measure:.4g}")
