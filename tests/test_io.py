"""HDF5 run files: layout, bit-for-bit restart, crash safety, clear errors."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest

import granflow as gf


def scene_and_state(n=40, seed=5):
    scene = gf.Scene(gf.FusedDisks.dumbbell(0.5), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    return scene, gf.initial_state(scene, n, 0.4, seed=seed)


def same_estimate(a, b):
    """Bit equality of two Estimates (nan == nan)."""
    for field in ("value", "error", "n_effective"):
        x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
        np.testing.assert_array_equal(x, y)
    assert (a.n_samples, a.cut, a.converged) == (b.n_samples, b.cut, b.converged)


def same_results(a, b):
    assert set(a) == set(b)
    for name in a:
        same_estimate(a[name], b[name])
    for obs, values in a.observables.items():
        for key, est in values.items():
            same_estimate(est, b.observables[obs][key])


def same_state(a, b):
    for field in ("positions", "velocities", "angles", "angular_velocities", "box"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert (a.time, a.shear_offset) == (b.time, b.shear_offset)


def test_file_holds_scene_settings_series_results_and_checkpoint(tmp_path):
    path = tmp_path / "run.h5"
    scene, state = scene_and_state()
    res = gf.Simulation(scene, state).run(strain=2, equilibrate="auto", out=path,
                                          progress=False)
    with h5py.File(path, "r") as f:
        a = f.attrs
        assert a["format"] == "granflow-run" and a["format_version"] == 2
        assert a["granflow_version"] == gf.__version__
        assert json.loads(a["rule"]) == {"type": "NormalRestitution", "e": 0.8}
        assert json.loads(a["boundary"])["shear_rate"] == 1.0
        assert json.loads(a["settings"])["sample_every"] == 0.1
        assert a["n_bodies"] == 40 and a["phase"] == "done"
        assert f["results/S"][()] == res["S"].value
        assert f["results/S"].attrs["error"] == res["S"].error
        assert f["results/T"].attrs["units"] == "m D^2 / tau^2"
        assert f["observables/temperature/series/T"].shape == (20,)
        assert f["observables/order/histograms/P_theta/density"].shape == (36,)
        assert f["observables/profiles/results/v_x"].shape == (10,)
        assert len(f["equilibration/T"]) == res.info["equilibrate_strain"] / 0.1
        assert "pos" in f["checkpoint/engine"] and "series/slab_n" in f[
            "checkpoint/observables/temperature"]
        assert f["state/positions"].shape == (40, 2)
    back = gf.load(path)
    assert isinstance(back, gf.Results) and back.path == str(path)
    same_results(res, back)
    assert back.info["samples"] == 20


def test_restart_from_the_file_is_bit_for_bit_the_uninterrupted_run(tmp_path):
    scene, state = scene_and_state()
    whole = gf.Simulation(scene, state)
    ref = whole.run(strain=3, equilibrate="auto", out=tmp_path / "whole.h5",
                    progress=False)
    part = gf.Simulation(scene, state)
    part.run(strain=1.2, equilibrate="auto", out=tmp_path / "part.h5", progress=False)
    del part
    resumed = gf.resume(tmp_path / "part.h5")
    res = resumed.run(strain=3, progress=False)
    same_state(whole.state, resumed.state)
    same_results(ref, res)
    same_results(gf.load(tmp_path / "whole.h5"), gf.load(tmp_path / "part.h5"))
    assert resumed.counters == whole.counters
    # a finished run continued without arguments stays as it is
    again = gf.resume(tmp_path / "whole.h5")
    same_results(ref, again.run(progress=False))


KILLED = textwrap.dedent("""
    import sys, granflow as gf
    sys.path.insert(0, {tests!r})
    from test_io import scene_and_state
    scene, state = scene_and_state()
    gf.Simulation(scene, state).run(strain=1e6, equilibrate="auto", out={out!r},
                                    progress=False, checkpoint_every=0.3)
""")


def test_a_killed_run_leaves_a_readable_file_that_continues_exactly(tmp_path):
    out = str(tmp_path / "killed.h5")
    code = KILLED.format(tests=os.path.dirname(__file__), out=out)
    proc = subprocess.Popen([sys.executable, "-c", code])
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:       # wait for a checkpoint with samples
            if os.path.exists(out) and gf.load(out).info["samples"] >= 30:
                break
            time.sleep(0.2)
        else:
            pytest.fail("the run wrote no checkpoint with samples in 120 s")
        time.sleep(0.5)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    res = gf.load(out)                            # readable after SIGKILL mid-write
    done = res.info["samples"]
    assert done >= 30 and res["T"].value > 0
    sim = gf.resume(out)
    strain = round((done + 7) * 0.1, 10)
    cont = sim.run(strain=strain, progress=False)
    scene, state = scene_and_state()
    ref_sim = gf.Simulation(scene, state)
    ref = ref_sim.run(strain=strain, equilibrate="auto", progress=False)
    same_state(ref_sim.state, sim.state)
    for name in ref:
        same_estimate(ref[name], cont[name])


def test_unusable_files_raise_one_clear_error(tmp_path):
    with pytest.raises(gf.RunFileError, match="no such file"):
        gf.load(tmp_path / "missing.h5")
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5 at all")
    with pytest.raises(gf.RunFileError, match="not a readable HDF5"):
        gf.load(junk)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = 1
    with pytest.raises(gf.RunFileError, match="not a granflow run file"):
        gf.load(other)
    scene, state = scene_and_state(n=32)
    good = tmp_path / "good.h5"
    gf.Simulation(scene, state).run(strain=1, equilibrate=0, out=good, progress=False)
    with h5py.File(good, "a") as f:
        del f["checkpoint/engine/pos"]
    with pytest.raises(gf.GranflowError):
        gf.resume(good)
    with pytest.raises(gf.ParameterError, match="exists"):
        gf.Simulation(scene, state).run(strain=1, out=good, progress=False)


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path):
    target = tmp_path / "f.bin"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with gf.io.atomic_path(target) as tmp:
            with open(tmp, "wb") as f:
                f.write(b"half")
            raise RuntimeError("killed")
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["f.bin"]


def test_observable_state_round_trips_exactly():
    scene, state = scene_and_state(n=32)
    sim = gf.Simulation(scene, state)
    sim.run(strain=1, equilibrate=0, progress=False)
    for o in sim.observables:
        fresh = gf.observables.from_dict(o.to_dict()).restore(scene, o.state_dict())
        assert fresh.n_samples == o.n_samples
        for key, series in o.series().items():
            np.testing.assert_array_equal(series, fresh.series()[key])


def test_results_say_what_was_measured(tmp_path):
    scene, state = scene_and_state()
    sim = gf.Simulation(scene, state)
    res = sim.run(strain=0.5, equilibrate=0.2, out=tmp_path / "r.h5", progress=False,
                  seed=7)
    phi = state.n * scene.shape.area / float(np.prod(state.box))
    for r in (res, gf.load(tmp_path / "r.h5")):
        assert r.scene.to_dict() == scene.to_dict()
        assert r.n_bodies == state.n and r.seed == 7
        assert r.area_fraction == pytest.approx(phi, rel=1e-12)


def test_a_format_1_file_loads_with_todays_keys_and_is_not_resumed(tmp_path):
    scene, state = scene_and_state()
    path = tmp_path / "old.h5"
    gf.Simulation(scene, state).run(strain=0.5, equilibrate=0.2, out=path, progress=False)
    with h5py.File(path, "r+") as f:              # as granflow wrote it before format 2
        f.attrs["format_version"] = 1
        g = f["observables/temperature/results"]
        g.move("Tx", "T_x")
    res = gf.load(path)
    assert "Tx" in res.observables["temperature"] and "T_x" not in res.observables["temperature"]
    assert res["Tx"].value == res.observables["temperature"]["Tx"].value
    with pytest.raises(gf.RunFileError, match="older granflow.*format 1.*cannot be continued"):
        gf.resume(path)

