"""How often Retrospective's step should grow back: CPU seconds per unit strain of
216 sheared dumbbells (L/D 1, e 0.8) for grow_after = 1, 2, 4, 8, 16, 64, at area
fractions 0.7 and 0.3 and user steps dt = 0.02 and 0.2 (the numbers quoted in
``Retrospective``'s docstring; about 3 minutes).

    python -m granflow.bench.engine.retrospective_grow_after
"""

import time

import granflow as gf


def main():
    for phi, strain in ((0.7, 0.5), (0.3, 2.0)):
        scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                         gf.LeesEdwards(1.0))
        sim = gf.Simulation(scene, gf.initial_state(scene, 216, phi, seed=1))
        sim.advance(10.0, record=False)
        start = sim.state
        gf.Simulation(scene, start, gf.Retrospective(0.02, diagnose=False)).advance(
            1e-6, record=False)  # compile outside the timings
        for dt in (0.02, 0.2):
            for grow_after in (1, 2, 4, 8, 16, 64):
                run = gf.Simulation(scene, start, gf.Retrospective(
                    dt, grow_after=grow_after, diagnose=False))
                cpu = time.process_time()
                run.advance(strain, record=False)
                cpu = time.process_time() - cpu
                c = run.counters
                print(f"phi {phi} dt {dt} grow_after {grow_after:2d}: "
                      f"{cpu / strain:.2f} CPU s / strain, "
                      f"{c['attempts'] / c['steps']:.2f} attempts / step", flush=True)


if __name__ == "__main__":
    main()
