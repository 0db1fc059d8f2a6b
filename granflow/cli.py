"""The ``granflow`` command line.

``granflow run``    the built-in default scene (216 dumbbells, L/D = 1, area fraction
                    0.5, e = 0.8, Lees-Edwards shear rate 1, strain 20): prints
                    collisions, collisions per second and the mean translational and
                    rotational kinetic energy per body.
``granflow bench``  speed benchmarks (``granflow bench --help``).

Bad input: one line on stderr and exit code 2.
"""

import argparse
import sys
import time

from .errors import GranflowError

DEFAULT_SCENE = {"aspect": 1.0, "n": 216, "area_fraction": 0.5, "restitution": 0.8,
                 "shear_rate": 1.0, "strain": 20.0, "seed": 1}


def _run(args):
    import granflow as gf

    cfg = DEFAULT_SCENE
    scene = gf.Scene(gf.FusedDisks.dumbbell(cfg["aspect"]),
                     gf.NormalRestitution(cfg["restitution"]),
                     gf.LeesEdwards(shear_rate=cfg["shear_rate"]))
    t0 = time.perf_counter()
    state = gf.initial_state(scene, cfg["n"], cfg["area_fraction"], seed=cfg["seed"])
    sim = gf.Simulation(scene, state)
    sim.advance(0.0, record=False)  # loads (or compiles) the loop
    t1 = time.perf_counter()
    duration = cfg["strain"] / cfg["shear_rate"]
    sim.advance(duration, record=False)
    wall = time.perf_counter() - t1
    final = sim.state
    trans, rot = final.kinetic_energy(scene.shape)
    collisions = sim.counters["collisions"]
    n = final.n
    print(f"scene: {n} dumbbells, L/D = {cfg['aspect']}, area fraction "
          f"{cfg['area_fraction']}, e = {cfg['restitution']}, Lees-Edwards shear rate "
          f"{cfg['shear_rate']}, strain {cfg['strain']}")
    print(f"start-up (initial state + compiled loop): {t1 - t0:.2f} s")
    print(f"collisions: {collisions}")
    print(f"collisions per second: {collisions / wall:.4g} (wall {wall:.2f} s)")
    print(f"mean translational kinetic energy per body (lab frame): {trans / n:.6g}")
    print(f"mean rotational kinetic energy per body: {rot / n:.6g}")
    overlaps = gf.testing.find_overlaps(scene, final)
    print(f"overlapping pairs at the end: {len(overlaps)}")
    return 0


def _parser():
    parser = argparse.ArgumentParser(prog="granflow", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("run", help="run the built-in default scene")
    from .bench import add_arguments

    add_arguments(sub.add_parser("bench", help="speed benchmarks"))
    return parser


def main(argv=None):
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        if args.command == "run":
            return _run(args)
        from .bench import main as bench_main

        return bench_main(args)
    except GranflowError as exc:
        print(f"granflow: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
