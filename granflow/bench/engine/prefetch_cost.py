"""CPU time per collision of the event loop with and without prefetching the next
event's data (``PREFETCH`` in ``granflow.integrators.event_loop``; the engine turns it
on from ``PREFETCH_MIN_BODIES`` bodies).

    python -m granflow.bench.engine.prefetch_cost [N] [disk|diskle|dumbbell] [ROUNDS]

One simulation (elastic periodic disks, disks e = 0.8 under Lees-Edwards shear rate 1,
or sheared dumbbells L/D 1 at e = 0.8; area fraction 0.5) after an untimed stretch;
then ROUNDS rounds (default 8), each advancing a chunk with either compiled variant of
the loop, in alternating order (both compiled beforehand). Prefetching changes no
value, so both variants continue the same trajectory. Chunks are long enough (about
1.7e5 collisions at N = 1e6) that the re-base at the end of each call, a pass over all
bodies, is a small part of them.
"""

import sys

import granflow as gf
from granflow.bench.speed import cpu_us_per_collision
from granflow.integrators.event_driven import loop_for


def scene_of(case):
    if case == "disk":
        return gf.Scene(gf.Disk(), gf.NormalRestitution(1.0), gf.Periodic())
    if case == "diskle":
        return gf.Scene(gf.Disk(), gf.NormalRestitution(0.8), gf.LeesEdwards(1.0))
    return gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                    gf.LeesEdwards(1.0))


def main(n=100_000, case="disk", rounds=8):
    scene = scene_of(case)
    sim = gf.Simulation(scene, gf.initial_state(scene, n, 0.5, seed=1))
    engine = sim.engine
    sim.advance(0.5 if n >= 100_000 else 2.0, record=False)
    variants = {"without prefetch": loop_for(scene, False, prefetch=False),
                "with prefetch": loop_for(scene, False, prefetch=True)}
    dt = 0.05 if n >= 1_000_000 else 2000.0 / n * (1.0 if case == "disk" else 0.5)
    for loop in variants.values():  # compile both
        engine.loops[False] = loop
        sim.advance(dt / 10, record=False)
    cost = {name: [] for name in variants}
    for k in range(rounds):
        order = list(variants) if k % 2 == 0 else list(reversed(variants))
        for name in order:
            engine.loops[False] = variants[name]
            cost[name].append(cpu_us_per_collision(sim, dt))
    for name, values in cost.items():
        print(f"{case} N={n} {name}: us per collision min {min(values):.3f}, all "
              + " ".join(f"{v:.2f}" for v in values))
    ratios = sorted(a / b for a, b in zip(cost["with prefetch"], cost["without prefetch"]))
    print(f"{case} N={n} with / without, per round: median {ratios[len(ratios) // 2]:.3f} "
          f"(range {ratios[0]:.3f} .. {ratios[-1]:.3f})")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000,
         sys.argv[2] if len(sys.argv) > 2 else "disk",
         int(sys.argv[3]) if len(sys.argv) > 3 else 8)
