"""CPU seconds a run with target errors spends checking them: 216 sheared dumbbells
(L/D 1, area fraction 0.3, e 0.98), automatic equilibration, measured until S +- 0.005
and T +- 1 % (at most strain 300), samples every 0.1 (about 15-40 s a round).

    python -m granflow.bench.engine.target_check_cost [ROUNDS]

Prints, per round, the run's CPU time, the CPU time of its target checks
(``Run.target_status``, timed around each call), how many checks it made and after
how many samples it stopped. The checks fall at ``stopping.target_check_due`` sample
counts, 10 per doubling, so together they cost a small multiple of one evaluation of
the final results.
"""

import sys
import time

import granflow as gf
from granflow import run as run_module

N, AREA_FRACTION, RESTITUTION, STRAIN = 216, 0.3, 0.98, 300.0
TARGET = {"S": 0.005, "T": 0.01}


def main(rounds=1):
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(RESTITUTION),
                     gf.LeesEdwards(1.0))
    gf.Simulation(scene, gf.initial_state(scene, N, AREA_FRACTION, seed=1)).run(
        strain=1.0, equilibrate=1.0, progress=False)                      # compile
    real = run_module.Run.target_status
    for k in range(rounds):
        spent = []

        def timed(self, cut=None):
            cpu = time.process_time()
            try:
                return real(self, cut)
            finally:
                spent.append(time.process_time() - cpu)

        run_module.Run.target_status = timed
        try:
            sim = gf.Simulation(scene, gf.initial_state(scene, N, AREA_FRACTION, seed=1))
            cpu = time.process_time()
            res = sim.run(strain=STRAIN, sample_every=0.1, target_error=TARGET,
                          progress=False)
            total = time.process_time() - cpu
        finally:
            run_module.Run.target_status = real
        print(f"round {k}: run {total:.2f} CPU s, {len(spent)} target checks "
              f"{sum(spent):.2f} CPU s, stopped by {res.info['stopped_by']} after "
              f"{res.info['samples']} samples ({res.info['collisions']} collisions)",
              flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1)
