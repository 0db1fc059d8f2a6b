"""The three definitions of the fluctuating velocity (granflow.observables.kinematics)
on one run each: T_x, T_y, T_w, T and the kinetic P_xx about the run's mean profile
(the paper's, the default), each snapshot's own slab means, and the imposed profile.

Reproduces the table in docs/conventions.md (216 dumbbells, L/D = 1, seed 3, strain
300 after automatic equilibration; about a minute):

    python examples/temperature_means.py
    python examples/temperature_means.py --quick  # 40 bodies, strain 2 + 3 (seconds)
"""

import argparse

import granflow as gf
from granflow.observables.kinematics import kinetic_stress_series, temperature_series
from granflow.statistics import mean_with_error

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--quick", action="store_true", help="tiny runs (seconds), for a test")
args = parser.parse_args()
# the full size: 216 bodies, automatic equilibration, strain 300 measured
n, run_options = ((40, {"strain": 3, "equilibrate": 2}) if args.quick
                  else (216, {"strain": 300}))

for phi, e in ((0.7, 0.7), (0.5, 0.8)):
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(e),
                     gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, n=n, area_fraction=phi, seed=3))
    temperature = gf.observables.GranularTemperature()
    sim.run(sample_every=0.1, progress=False,
            observables=[temperature, gf.observables.Stress()], **run_options)
    cut = temperature.resolve_cut("auto")
    sums = temperature.slab_series()
    print(f"area fraction {phi}, e {e} (cut {cut} samples)")
    for mean in ("run", "snapshot", "imposed"):
        tx, ty, tw = temperature_series(sums, scene, mean, cut)
        pxx = kinetic_stress_series(sums, scene.shape, temperature.area, mean, cut)[0]
        values = {"T_x": tx, "T_y": ty, "T_w": tw, "T": (tx + ty + tw) / 3, "P_kin_xx": pxx}
        print(f"  {mean:9s}", "  ".join(f"{k} {mean_with_error(v, cut)}"
                                        for k, v in values.items()))
