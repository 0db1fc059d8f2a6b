"""``granflow bench growth``: how the cost per collision grows with N, timed in one process.

The target (docs/performance.md, "Targets"): the cost per collision of elastic disks
in a periodic box (area fraction 0.5) grows less than 2x from N = 1e3 to N = 1e6. Two
cases of the speed bench (``granflow bench --case disk-periodic-e1-N1000 --case
disk-periodic-e1-N1000000``) run in separate processes a minute apart, and on a shared
machine the N = 1e6 case moves by up to 30 % from one process to the next
(docs/performance.md, "What is measured"), so their ratio measures the machine as much
as the code. Here both systems live in one process and are
timed in alternation:

1. the initial state of each size (seed 1), ``Simulation``, ``advance(0)`` (compiled or
   loaded, untimed), then ``EQUILIBRATION_TIME`` time units untimed (as the speed bench);
2. ``rounds`` rounds, each advancing one chunk of each size (the order alternating from
   round to round), every chunk sized from the equilibration's rate to take about
   ``CHUNK_CPU_S`` of CPU time; cost = CPU time per collision of the chunk
   (``bench.cpu_us_per_collision``: other jobs on the machine disturb CPU time less
   than wall time);
3. per round the ratio large / small, taken seconds apart. The result ``growth`` is the
   median over rounds; ``growth_mean`` +- ``growth_sem`` (standard error of the mean,
   from the rounds' scatter) and the range ``growth_min`` .. ``growth_max`` are its
   error bars.

``--compare-c`` runs the C yardstick (``bench.yardstick``) at both sizes, alternately,
``C_ROUNDS`` times, and reports its growth (median over rounds of the ratio of its
collision rates) beside granflow's. ``--quick``: N = 1e3 -> 1e5, 4 rounds (about 10 s;
not the target's sizes).
"""

import json
import math
import sys
import time

import numpy as np

import granflow as gf

from ..errors import GranflowError
from .speed import (C_MIN_COLLISIONS, EQUILIBRATION_TIME, SEED, _run_c,
                    cpu_us_per_collision, yardstick)

AREA_FRACTION = 0.5
CHUNK_CPU_S = 1.0
SIZES = {"full": (1000, 1_000_000), "quick": (1000, 100_000)}
ROUNDS = {"full": 8, "quick": 4}
C_ROUNDS = 3


def _equilibrated(gf, n, chunk_cpu_s):
    """(simulation, chunk duration) for elastic periodic disks: equilibrated, and the
    simulated time that takes about chunk_cpu_s of CPU time at the equilibration's rate."""
    scene = gf.Scene(gf.Disk(), gf.NormalRestitution(1.0), gf.Periodic())
    sim = gf.Simulation(scene, gf.initial_state(scene, n, AREA_FRACTION, seed=SEED))
    sim.advance(0.0, record=False)
    start = time.process_time()
    sim.advance(EQUILIBRATION_TIME, record=False)
    spent = max(time.process_time() - start, 1e-6)
    return sim, EQUILIBRATION_TIME * chunk_cpu_s / spent


def _progress(text):
    """One line of progress on stderr (stdout keeps only the result)."""
    print(f"granflow bench growth: {text}", file=sys.stderr, flush=True)


def measure(n_small, n_large, rounds, chunk_cpu_s=CHUNK_CPU_S, progress=_progress):
    """The paired measurement (module docstring); returns the result dict (JSON-able).
    ``progress``: called with a line of text at each stage (None: silent)."""
    progress = progress or (lambda text: None)
    if not (2 <= n_small < n_large) or rounds < 2:
        raise GranflowError(f"growth needs 2 <= n_small < n_large and rounds >= 2, got "
                            f"{n_small}, {n_large}, {rounds}")
    runs = []
    for n in (n_small, n_large):
        progress(f"N = {n}: initial state and {EQUILIBRATION_TIME:g} time units untimed")
        runs.append(_equilibrated(gf, n, chunk_cpu_s))
    cost = np.zeros((rounds, 2))
    for r in range(rounds):
        for s in ((0, 1) if r % 2 == 0 else (1, 0)):
            sim, chunk = runs[s]
            cost[r, s] = cpu_us_per_collision(sim, chunk)
        progress(f"round {r + 1}/{rounds}: {cost[r, 1] / cost[r, 0]:.3f}")
    ratio = cost[:, 1] / cost[:, 0]
    sem = float(np.std(ratio, ddof=1) / math.sqrt(rounds))
    return {"case": f"growth-disk-periodic-e1-N{n_small}-N{n_large}", "shape": "disk",
            "boundary": "periodic", "restitution": 1.0, "area_fraction": AREA_FRACTION,
            "n_small": n_small, "n_large": n_large, "rounds": rounds, "clock": "cpu",
            "us_per_collision_small": float(np.median(cost[:, 0])),
            "us_per_collision_large": float(np.median(cost[:, 1])),
            "us_small_rounds": cost[:, 0].tolist(), "us_large_rounds": cost[:, 1].tolist(),
            "growth": float(np.median(ratio)), "growth_mean": float(np.mean(ratio)),
            "growth_sem": sem, "growth_min": float(ratio.min()),
            "growth_max": float(ratio.max())}


def compare_c(script, n_small, n_large, rounds=C_ROUNDS):
    """Keys c_*: the C yardstick's growth, its two sizes run alternately ``rounds`` times
    (each run times C_MIN_COLLISIONS collisions)."""
    rates = np.zeros((rounds, 2))
    for r in range(rounds):
        _progress(f"C yardstick, round {r + 1}/{rounds}")
        for s, n in enumerate((n_small, n_large)):
            rates[r, s] = _run_c(script, n, AREA_FRACTION, 1.0, "periodic",
                                  C_MIN_COLLISIONS)["coll_per_s"]
    ratio = rates[:, 0] / rates[:, 1]
    return {"c_rounds": rounds, "c_collisions_per_s_small": float(np.median(rates[:, 0])),
            "c_collisions_per_s_large": float(np.median(rates[:, 1])),
            "c_growth": float(np.median(ratio)), "c_growth_min": float(ratio.min()),
            "c_growth_max": float(ratio.max())}


def _line(r):
    """The text line of a result."""
    text = (f"growth N={r['n_small']} -> N={r['n_large']} (elastic periodic disks, "
            f"{r['rounds']} paired rounds, CPU time): "
            f"{r['us_per_collision_small']:.3f} -> {r['us_per_collision_large']:.3f} "
            f"us/collision, growth {r['growth']:.3f} (mean {r['growth_mean']:.3f} "
            f"+- {r['growth_sem']:.3f}, rounds {r['growth_min']:.3f} .. "
            f"{r['growth_max']:.3f})")
    if "c_growth" in r:
        text += (f"  C {r['c_collisions_per_s_small']:.3g} -> "
                 f"{r['c_collisions_per_s_large']:.3g} coll/s, growth {r['c_growth']:.3f} "
                 f"({r['c_growth_min']:.3f} .. {r['c_growth_max']:.3f})")
    return text


def main(args):
    """``granflow bench growth [--quick] [--json] [--compare-c]``."""
    mode = "quick" if args.quick else "full"
    script = yardstick() if args.compare_c else None
    n_small, n_large = SIZES[mode]
    result = measure(n_small, n_large, ROUNDS[mode])
    if script is not None:
        result.update(compare_c(script, n_small, n_large))
    print(json.dumps(result) if args.json else _line(result), flush=True)
    return 0
