"""CPU time per collision of a scene, for A/B comparisons of engine versions.

    python -m granflow.bench.engine.cpu_per_collision disk,diskle,dumb 10000

Cases: ``disk`` elastic disks in a periodic box, ``diskle`` disks e = 0.8 under
Lees-Edwards (shear rate 1), ``dumb`` dumbbells L/D = 1, e = 0.8, Lees-Edwards; all at
area fraction 0.5, seed 1. Each case runs ``advance(2.0)`` untimed, then eight chunks of
``advance(0.3 * 1e4 / N)`` timed with ``time.process_time`` (CPU time, so other jobs on
the machine disturb it less than wall time) and prints the minimum and median us per
collision. Compare two versions by running it alternately with ``PYTHONPATH`` set to
each checkout, a few seconds apart (docs/performance.md).
"""

import sys

import granflow as gf
from granflow.bench.speed import cpu_us_per_collision


def scene(case):
    if case == "disk":
        return gf.Scene(gf.Disk(), gf.NormalRestitution(1.0), gf.Periodic())
    if case == "diskle":
        return gf.Scene(gf.Disk(), gf.NormalRestitution(0.8), gf.LeesEdwards(1.0))
    if case == "dumb":
        return gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                        gf.LeesEdwards(1.0))
    raise SystemExit(f"unknown case {case!r}: use disk, diskle or dumb")


def main(cases, n):
    for case in cases:
        sc = scene(case)
        sim = gf.Simulation(sc, gf.initial_state(sc, n, 0.5, seed=1))
        sim.advance(2.0, record=False)
        per = []
        for _ in range(8):
            per.append(cpu_us_per_collision(sim, 0.3 * 1e4 / n))
        per.sort()
        print(f"{case} N={n} us/collision min {per[0]:.3f} median {per[4]:.3f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1].split(",") if len(sys.argv) > 1 else ["disk", "diskle", "dumb"],
         int(sys.argv[2]) if len(sys.argv) > 2 else 10000)
