"""A parameter sweep: sheared dumbbells (L/D = 1) over area fraction x restitution.

Every scene is one run with its own run file (``sweep/phi0.4_e0.8.h5``), and the table
of S, T, p and nu (each with one standard error) over all scenes is printed and saved
as ``sweep/sweep.csv``. Running the script again reuses the run files it finds:
finished runs are read back with ``gf.load``, interrupted ones (Ctrl-C, a killed job)
are continued from their last checkpoint.

    python examples/sweep.py            # 9 scenes x 216 bodies, strain <= 100 each
    python examples/sweep.py --quick    # 4 tiny scenes, a few seconds in all
    python examples/sweep.py --out other_folder

(delete the folder, or give another --out, to start afresh)

Units: D = m = 1, tau = 1 / shear rate (T in m D^2 / tau^2, p in m / tau^2, nu in
1 / tau); S is dimensionless.
"""

import argparse
import csv
import itertools
import os
import sys

import granflow as gf

QUANTITIES = ("S", "T", "p", "nu")

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--quick", action="store_true", help="tiny runs (seconds), for a test")
parser.add_argument("--out", default="sweep", help="folder of the run files and the CSV")
args = parser.parse_args()

if args.quick:
    area_fractions, restitutions = (0.3, 0.5), (0.7, 0.9)
    n, run_options = 40, {"strain": 4, "equilibrate": 2}
else:
    area_fractions, restitutions = (0.2, 0.4, 0.6), (0.7, 0.8, 0.9)
    # equilibrate until steady, then measure until S and T are known to +-0.005 and
    # 1 % (or strain 100, whichever comes first)
    n, run_options = 216, {"strain": 100, "equilibrate": "auto",
                           "target_error": {"S": 0.005, "T": 0.01}}



def measure(phi, e):
    """The Results of one scene: read back, continued, or run anew."""
    path = os.path.join(args.out, f"phi{phi:g}_e{e:g}.h5")
    if os.path.exists(path):
        res = gf.load(path)                       # a run file from an earlier sweep
        if res.info["phase"] != "done":           # interrupted: finish it
            res = gf.resume(path).run(progress=False)
        return res
    scene = gf.Scene(shape=gf.FusedDisks.dumbbell(aspect=1.0),
                     rule=gf.NormalRestitution(e),
                     boundary=gf.LeesEdwards(shear_rate=1.0))
    state = gf.initial_state(scene, n=n, area_fraction=phi, seed=1)
    sim = gf.Simulation(scene, state)
    return sim.run(out=path, seed=1, progress=False, **run_options)


os.makedirs(args.out, exist_ok=True)
rows = []
for phi, e in itertools.product(area_fractions, restitutions):
    try:
        res = measure(phi, e)
    except KeyboardInterrupt:  # the run file keeps its last checkpoint
        sys.exit(f"interrupted at phi {phi:g}, e {e:g}: run the script again to continue")
    row = {"area_fraction": phi, "restitution": e}
    for name in QUANTITIES:
        row[name] = res[name].value                # mean ...
        row[f"{name}_err"] = res[name].error       # ... and its standard error
        row[f"{name}_trusted"] = res[name].trusted  # False: the error is a lower bound
    row["strain"] = res.info["strain"]
    row["collisions"] = res.info["collisions"]
    rows.append(row)
    print(f"phi {phi:<4g} e {e:<4g} " + "  ".join(
        f"{name} {res[name].value:.4g} +- {res[name].error:.2g}" for name in QUANTITIES))

table = os.path.join(args.out, "sweep.csv")
with open(table, "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print(f"wrote {table} ({len(rows)} scenes); run files in {args.out}/")
