"""A new hard shape from the public API: an asymmetric "snowman" of two fused disks
(diameters 1 and 0.6, touching), checked against the kernel contract and sheared.

``gf.FusedDisks(offsets, diameters)`` takes the disk centres in the body frame,
measured from the body's centre of mass, which must be the centroid of the union of
the disks (for a body of uniform density; give ``moment_of_inertia`` for any other);
``gf.FusedDisks.centred(offsets, diameters)`` takes them from any point and shifts
them so (the centroid of overlapping disks is computed exactly, from the union's
boundary). ``granflow.testing`` then checks the shape's
contact kernels and a collision rule on it (docs/kernels.md) before it is run.

    python examples/new_shape.py            # 216 snowmen, strain <= 100
    python examples/new_shape.py --quick    # 40 bodies, strain 4 (seconds)

Units: D = 1 (the large disk's diameter), m = 1, tau = 1 / shear rate.
"""

import argparse

import numpy as np

import granflow as gf

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--quick", action="store_true", help="a tiny run (seconds), for a test")
args = parser.parse_args()

# -- the shape ----------------------------------------------------------------------
big, small = 1.0, 0.6
distance = 0.5 * (big + small)                  # centre to centre: the disks touch
snowman = gf.FusedDisks.centred(offsets=[[0.0, 0.0], [distance, 0.0]],
                                diameters=[big, small])
print(f"snowman: area {snowman.area:.4f} D^2, moment of inertia "
      f"{snowman.moment_of_inertia:.4f} m D^2, bounding radius "
      f"{snowman.bounding_radius:.4f} D")

# -- the contract kit: raises AssertionError with the first violation ----------------
rule = gf.NormalRestitution(0.8)
gf.testing.check_shape_contact(snowman, examples=50 if args.quick else 500)
gf.testing.check_rule_conservation(rule, snowman)
print("contract checks passed (contact kernels, collision rule)")

# -- a sheared run ---------------------------------------------------------------------
n, strain, equilibrate = (40, 4, 2) if args.quick else (216, 100, "auto")
scene = gf.Scene(shape=snowman, rule=rule, boundary=gf.LeesEdwards(shear_rate=1.0))
state = gf.initial_state(scene, n=n, area_fraction=0.5, seed=1)
sim = gf.Simulation(scene, state)
res = sim.run(strain=strain, equilibrate=equilibrate, progress=False,
              target_error={"S": 0.005, "T": 0.01})

# no two bodies overlap at the end of the run (a wrong contact kernel would let them)
assert len(gf.testing.find_overlaps(scene, sim.state)) == 0
for name in ("S", "theta_p", "T", "nu"):
    est = res[name]
    print(f"{name:<8} {est.value:.4g} +- {est.error:.2g} {res.units[name]}")
print(f"director at {np.degrees(res['theta_p'].value):.1f} degrees to the flow; "
      f"{res.info['collisions']} collisions over strain {res.info['strain']:g}")
