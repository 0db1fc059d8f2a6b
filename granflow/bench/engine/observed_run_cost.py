"""CPU seconds of a run with the paper's observables against the engine alone: 216
sheared dumbbells (L/D 1, area fraction 0.5, e 0.8), strain 200 sampled every 0.1,
from one state after strain 20 (about 15 s).

    python -m granflow.bench.engine.observed_run_cost [ROUNDS]

Prints, per round, the CPU time of ``advance`` over the strain unobserved; of
``observe`` over the same strain with an observable that measures nothing but needs
the log and the state (what stopping the engine at every sample, recording the log
and synchronising the state cost); of ``Simulation.run`` with ``observables.paper()``
over the same strain; and the run's excess over each of the first two (what the
observables and the run driver cost with, then without, that cost of sampling).
"""

import sys
import time

import granflow as gf

N, AREA_FRACTION, STRAIN, SAMPLE_EVERY = 216, 0.5, 200.0, 0.1


class Unmeasured(gf.observables.Observable):
    """Measures nothing, but needs the log and the state: the driver stops the engine
    at every sample, records the interval's collision log and synchronises the state."""

    name = "unmeasured"
    needs = "both"


def main(rounds=2):
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    sim = gf.Simulation(scene, gf.initial_state(scene, N, AREA_FRACTION, seed=1))
    sim.advance(20.0, record=False)
    start = sim.state
    gf.Simulation(scene, start).run(strain=1.0, equilibrate=0, progress=False)  # compile
    for k in range(rounds):
        engine = gf.Simulation(scene, start)
        cpu = time.process_time()
        engine.advance(STRAIN, record=False)
        alone = time.process_time() - cpu
        pieces = gf.Simulation(scene, start)
        cpu = time.process_time()
        gf.observables.observe(pieces, [Unmeasured()], STRAIN, SAMPLE_EVERY)
        stopping = time.process_time() - cpu
        observed = gf.Simulation(scene, start)
        cpu = time.process_time()
        observed.run(strain=STRAIN, equilibrate=0, sample_every=SAMPLE_EVERY,
                     progress=False)
        run = time.process_time() - cpu
        print(f"round {k}: engine alone {alone:.2f} s, sample by sample {stopping:.2f} s, "
              f"run with paper() {run:.2f} s, observables and driver {run - alone:.2f} s "
              f"({run - stopping:.2f} s beyond sampling the engine) "
              f"({engine.counters['collisions']} collisions, "
              f"{int(STRAIN / SAMPLE_EVERY)} samples)", flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
