"""Growth of the cost per collision from N = 1e3 to N = 1e6, measured as a ratio in one
process (the issue's target: less than 2x).

    python examples/growth_cost.py [N_SMALL] [N_LARGE] [ROUNDS]

Elastic periodic disks at area fraction 0.5, one simulation of each size after an
untimed stretch; then ROUNDS rounds (default 8), each advancing a chunk of the small
and a chunk of the large system (about 1.7e5 collisions each, in alternating order),
CPU us per collision. Separate runs of ``granflow bench`` minutes apart move the
small case by 10 % on this shared machine, which the ratio of one round, taken
seconds apart, does not see.
"""

import sys

import numpy as np

import granflow as gf
from granflow.bench import cpu_us_per_collision


def main(n_small=1_000, n_large=1_000_000, rounds=8):
    scene = gf.Scene(gf.Disk(), gf.NormalRestitution(1.0), gf.Periodic())
    sims, chunks = [], []
    for n in (n_small, n_large):
        sim = gf.Simulation(scene, gf.initial_state(scene, n, 0.5, seed=1))
        sim.advance(0.5 if n >= 100_000 else 2.0, record=False)
        sims.append(sim)
        chunks.append(0.05 * 1e6 / n)  # about 1.7e5 collisions
    cost = np.zeros((rounds, 2))
    for r in range(rounds):
        order = (0, 1) if r % 2 == 0 else (1, 0)
        for s in order:
            cost[r, s] = cpu_us_per_collision(sims[s], chunks[s])
    ratio = cost[:, 1] / cost[:, 0]
    for s, n in enumerate((n_small, n_large)):
        print(f"N={n}: us per collision median {np.median(cost[:, s]):.3f}, all "
              + " ".join(f"{v:.2f}" for v in cost[:, s]))
    print(f"growth N={n_large} / N={n_small}: median {np.median(ratio):.3f} "
          f"(rounds {ratio.min():.3f} .. {ratio.max():.3f})")


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:3]]
    main(*args, *([int(sys.argv[3])] if len(sys.argv) > 3 else []))
