"""Inelastic collapse is reported, not hung on (EventDriven)."""

from conftest import run_isolated


def test_dense_cold_e03_collapses_quickly():
    """e = 0.3, area fraction 0.7 dumbbells (L/D = 0.5), no shear, started cold (the
    melt's speeds divided by 100). Could go wrong: the collision rate diverges and the
    loop spins forever at one instant. It must raise InelasticCollapse with the time,
    the bodies and the TCModel advice within seconds of compiled time (the subprocess
    limit includes the compile)."""
    out = run_isolated("""
        import time, granflow as gf
        scene = gf.Scene(gf.FusedDisks.dumbbell(0.5), gf.NormalRestitution(0.3),
                         gf.Periodic())
        st = gf.initial_state(scene, 200, 0.7, seed=1)
        st.velocities /= 100.0
        st.angular_velocities /= 100.0
        sim = gf.Simulation(scene, st)
        sim.advance(1e-6, record=False)  # compile
        t0 = time.perf_counter()
        try:
            for _ in range(10000):
                sim.advance(10.0, record=False)
            print("NOT RAISED")
        except gf.InelasticCollapse as e:
            assert e.particles and e.collisions > 0 and e.time > 0, e
            assert "TCModel" in str(e), e
            print("RAISED", time.perf_counter() - t0)
    """, timeout=180)
    assert "RAISED" in out and "NOT RAISED" not in out, out
    assert float(out.split()[-1]) < 10.0


def test_tc_model_keeps_running():
    """The remedy named in the message: the same system with TCModel(e, 1e-6) runs."""
    out = run_isolated("""
        import granflow as gf
        rule = gf.TCModel(gf.NormalRestitution(0.3), 1e-6)
        scene = gf.Scene(gf.FusedDisks.dumbbell(0.5), rule, gf.Periodic())
        st = gf.initial_state(scene, 200, 0.7, seed=1)
        st.velocities /= 100.0
        st.angular_velocities /= 100.0
        sim = gf.Simulation(scene, st)
        sim.advance(5.0, record=False)
        print("RAN", sim.counters["collisions"])
    """, timeout=180)
    assert "RAN" in out
