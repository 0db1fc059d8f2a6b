"""Inelastic collapse is reported, not hung on (EventDriven); the TC model removes it.

Both run in a fresh interpreter with a timeout (``run_isolated``): a loop spinning
forever at one instant in compiled code cannot be interrupted otherwise. What they
check is counted, not timed: the machine is shared, and the number of collisions the
loop needs to detect a collapse is what "quickly" means.
"""

import json
import textwrap

import pytest

from hard_case_helpers import run_isolated

# the cold dense scene of both tests: e = 0.3, area fraction 0.7 dumbbells (L/D = 0.5),
# no shear, the melt's speeds divided by 100
SCENE = """
    import json, math
    import numpy as np
    import granflow as gf
    from granflow.testing import check_logged_restitution, find_overlaps, since_previous

    def cold_state(scene):
        st = gf.initial_state(scene, 200, 0.7, seed=1)
        st.velocities /= 100.0
        st.angular_velocities /= 100.0
        return st
"""


def test_dense_cold_e03_collapses_quickly():
    """Could go wrong: the collision rate diverges and the loop spins forever at one
    instant. It must raise InelasticCollapse (with plain e = 0.3 it happens at t ~ 135)
    naming the bodies of the diverging burst, with the time, their collision count and
    the TCModel advice, after a bounded number of collisions (2364 here; the bound is
    20 000 = 100 collisions per body), and every state before it is overlap-free; the
    state it leaves is the one at the collapse (its time, no overlaps)."""
    out = run_isolated(textwrap.dedent(SCENE) + textwrap.dedent("""
        scene = gf.Scene(gf.FusedDisks.dumbbell(0.5), gf.NormalRestitution(0.3),
                         gf.Periodic())
        sim = gf.Simulation(scene, cold_state(scene))
        overlaps = []
        try:
            for _ in range(100):
                start = sim.time
                sim.advance(10.0)
                overlaps += find_overlaps(scene, sim.state)
            print(json.dumps({"raised": False}))
        except gf.InelasticCollapse as e:
            log = e.log
            # the collisions of the last 1e-6 time units: the burst (101 collisions in a
            # row, each within collapse_time ~ 7e-9 of the last), nothing else (the
            # cold fluid has ~20 collisions per time unit)
            burst = log.time >= log.time[-1] - 1e-6
            print(json.dumps({
                "raised": True, "time": e.time, "particles": list(e.particles),
                "collisions": e.collisions, "message": str(e), "overlaps": overlaps,
                "total": sim.counters["collisions"], "start": start,
                "after": sim.time, "overlaps_after": find_overlaps(scene, sim.state),
                "log_end": float(log.time[-1]), "burst": int(burst.sum()),
                "burst_bodies": sorted(set(log.i[burst].tolist()) | set(log.j[burst].tolist())),
                "named_pairs": int(np.count_nonzero(np.isin(log.i[burst], e.particles)
                                                    & np.isin(log.j[burst], e.particles))),
                "last_pair": [int(log.i[-1]), int(log.j[-1])],
            }))
    """), timeout=300)
    r = json.loads(out.strip().splitlines()[-1])
    assert r["raised"], "no InelasticCollapse in 1000 time units"
    assert r["overlaps"] == []                     # every state before the collapse
    assert r["start"] < r["time"] <= r["start"] + 10.0 and r["time"] > 100.0
    assert r["log_end"] == pytest.approx(r["time"], abs=1e-9)
    # the state it leaves is the state at the collapse: its time, no overlaps
    assert r["after"] == pytest.approx(r["time"], abs=1e-9)
    assert r["overlaps_after"] == []
    assert r["total"] <= 20_000                   # detected after a bounded count
    assert r["collisions"] > 100                   # more than collapse_count in a row
    # the named bodies (those with 10 or more collisions in a row, and the last pair)
    # are in the burst at the collapse instant and make most of it (a neighbour may
    # take part in a few of its collisions: here 158 of its 168 are between named
    # bodies, one of its 6 bodies is not named); the message names them, the time and
    # the remedy
    assert len(r["particles"]) >= 2 and set(r["last_pair"]) <= set(r["particles"])
    assert r["burst"] > 100 and set(r["particles"]) <= set(r["burst_bodies"])
    assert r["named_pairs"] >= 0.8 * r["burst"]
    assert str(r["particles"][:20]) in r["message"]
    assert f"{r['time']:.10g}" in r["message"] and "TCModel" in r["message"]


def test_tc_model_keeps_running():
    """The remedy named in the message: the same system with TCModel(e, 1e-6) runs past
    the plain rule's collapse (t ~ 135) to t = 200, overlap-free, conserving momentum;
    the model really acts (some collisions come within the contact time of a previous
    one of either partner) and every collision follows its law: e = 1 within the
    contact time, else 0.3 (granflow.testing.check_logged_restitution on the whole log,
    which starts with the run, so the times since previous collisions are known)."""
    out = run_isolated(textwrap.dedent(SCENE) + textwrap.dedent("""
        rule = gf.TCModel(gf.NormalRestitution(0.3), 1e-6)
        scene = gf.Scene(gf.FusedDisks.dumbbell(0.5), rule, gf.Periodic())
        st = cold_state(scene)
        sim = gf.Simulation(scene, st)
        sh = scene.shape
        k0 = float(sum(st.kinetic_energy(sh)))
        p0 = st.velocities.sum(axis=0)
        log = sim.advance(200.0)
        si, sj = since_previous(log, st.n)
        e = np.where(np.minimum(si, sj) < rule.contact_time, 1.0, rule.rule.e)
        # contact speeds: the energy only falls, so |v| <= sqrt(2 k0 / m), |w| <=
        # sqrt(2 k0 / I), arms <= the bounding radius
        speed = 2.0 * (math.sqrt(2.0 * k0 / sh.mass)
                       + sh.bounding_radius * math.sqrt(2.0 * k0 / sh.moment_of_inertia))
        law = check_logged_restitution(sh, log, e, speed)
        k1 = float(sum(sim.state.kinetic_energy(sh)))
        print(json.dumps({
            "time": sim.time, "collisions": sim.counters["collisions"], "logged": len(log),
            "elastic": int(np.count_nonzero(e == 1.0)),
            "overlaps": find_overlaps(scene, sim.state),
            "dp": float(np.abs(sim.state.velocities.sum(axis=0) - p0).max()),
            "k0": k0, "k1": k1, "law": float(law.sum()),
        }))
    """), timeout=300)
    r = json.loads(out.strip().splitlines()[-1])
    assert r["time"] == 200.0
    assert 1000 < r["collisions"] == r["logged"] < 1_000_000  # 26993 here
    assert r["elastic"] > 10                                  # 80 here
    assert r["overlaps"] == []
    # momentum: each collision rounds +-P (|P| <= |v| ~ 1e-2) a few times
    assert r["dp"] <= 1e-13
    # the states lost what the law predicts from the impulses (rounding of a few EPS
    # per collision of energies <= k0)
    assert abs((r["k0"] - r["k1"]) - r["law"]) <= 1e-15 * r["collisions"] * r["k0"]
    assert r["k0"] - r["k1"] > 0.5 * r["k0"]                  # it did cool
