"""Shear 216 inelastic dumbbells and print the collision rate and granular temperature.

    python examples/shear_dumbbells.py
"""

import numpy as np

import granflow as gf

scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                 gf.LeesEdwards(shear_rate=1.0))
state = gf.initial_state(scene, n=216, area_fraction=0.5, seed=1)
sim = gf.Simulation(scene, state)
sim.advance(20.0, record=False)          # let the shear flow reach its steady state
log = sim.advance(20.0)
final = sim.state
peculiar = final.velocities.copy()
peculiar[:, 0] -= scene.boundary.streaming_velocity(final.positions[:, 1], final.box)
print(f"collision frequency per body: {2 * len(log) / (final.n * 20.0):.4g}")
print(f"translational temperature:    {0.5 * np.mean(np.sum(peculiar ** 2, axis=1)):.4g}")
print(f"energy lost per unit time:    {log.energy_lost.sum() / 20.0:.4g}")
