"""Does the order of body labels matter at large N? CPU time per collision of elastic
periodic disks (area fraction 0.5) as built by ``initial_state`` (labels in near cell
order), with shuffled labels, and with labels sorted by cell row.

    python -m granflow.bench.engine.body_order_cost 1000000

Each variant: ``advance(0.1)`` untimed, then three chunks of ``advance(0.3e6 / N)``
timed with ``time.process_time``. docs/performance.md quotes its numbers.
"""

import sys

import numpy as np

import granflow as gf
from granflow.bench.speed import cpu_us_per_collision


def us_per_collision(scene, state, label, n):
    sim = gf.Simulation(scene, state)
    sim.advance(0.1, record=False)
    per = []
    for _ in range(3):
        per.append(cpu_us_per_collision(sim, 0.3e6 / n))
    print(label, "us/collision", [round(p, 3) for p in per], flush=True)
    return sim.state


def relabelled(state, order):
    return gf.State(state.positions[order], state.velocities[order], state.angles[order],
                    state.angular_velocities[order], state.box)


def main(n):
    scene = gf.Scene(gf.Disk(), gf.NormalRestitution(1.0), gf.Periodic())
    state = us_per_collision(scene, gf.initial_state(scene, n, 0.5, seed=1), "as built", n)
    us_per_collision(scene, relabelled(state, np.random.default_rng(0).permutation(n)),
                     "shuffled", n)
    rows = np.lexsort((state.positions[:, 0] // 1.0, state.positions[:, 1] // 1.0))
    us_per_collision(scene, relabelled(state, rows), "cell-sorted", n)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000)
