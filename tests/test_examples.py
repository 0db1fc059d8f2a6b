"""Every script in examples/ runs in its quick mode (a subprocess, in a temporary
folder) and writes what it promises, with sensible values."""

import csv
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import granflow as gf

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|nan|inf"


def run_example(name, tmp_path, *extra):
    """Run examples/<name> --quick in ``tmp_path``; its stdout (exit code 0 asserted)."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, str(EXAMPLES / name), "--quick", *extra],
                          check=False, cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, f"{name} failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def estimates(stdout):
    """name -> (value, error) of the lines "name value +- error [units]"."""
    found = {}
    for m in re.finditer(rf"^\s*(\S+)\s+({NUMBER})\s+\+-\s+({NUMBER})", stdout, re.MULTILINE):
        found[m.group(1)] = (float(m.group(2)), float(m.group(3)))
    return found


def check_paper_values(s, t, p=1.0, nu=1.0):
    assert 0.0 < s < 1.0
    assert t > 0.0 and p > 0.0 and nu > 0.0
    assert all(math.isfinite(x) for x in (s, t, p, nu))


def test_every_example_is_tested():
    scripts = {p.name for p in EXAMPLES.glob("*.py")}
    assert scripts == set(CHECKS), f"examples without a test: {scripts - set(CHECKS)}"
    readme = (EXAMPLES / "README.md").read_text()
    assert all(name in readme for name in scripts)


def check_sweep(tmp_path):
    run_example("sweep.py", tmp_path)
    folder = tmp_path / "sweep"
    with open(folder / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    grid = {(float(r["area_fraction"]), float(r["restitution"])) for r in rows}
    assert grid == {(0.3, 0.7), (0.3, 0.9), (0.5, 0.7), (0.5, 0.9)}
    for r in rows:
        check_paper_values(*(float(r[k]) for k in ("S", "T", "p", "nu")))
        for k in ("S", "T", "p", "nu"):
            assert 0.0 < float(r[f"{k}_err"]) < abs(float(r[k]))
        # the run file of the scene holds the same result
        phi, e = float(r["area_fraction"]), float(r["restitution"])
        res = gf.load(folder / f"phi{phi:g}_e{e:g}.h5")
        assert res["T"].value == pytest.approx(float(r["T"]), rel=1e-12)
    # a more elastic system is hotter: T grows with e at each area fraction
    t = {(float(r["area_fraction"]), float(r["restitution"])): float(r["T"]) for r in rows}
    assert t[0.3, 0.9] > t[0.3, 0.7] and t[0.5, 0.9] > t[0.5, 0.7]
    # run again: the run files are reused (read back, not overwritten), same table
    before = (folder / "sweep.csv").read_text()
    run_example("sweep.py", tmp_path)
    assert (folder / "sweep.csv").read_text() == before


def check_custom_observable(tmp_path):
    out = estimates(run_example("custom_observable.py", tmp_path))
    res = gf.load(tmp_path / "custom_observable.h5")
    impulse = res["impulse"]
    assert math.isfinite(impulse.value) and impulse.value > 0.0
    assert math.isfinite(impulse.error) and 0.0 < impulse.error < impulse.value
    assert out["impulse"][0] == pytest.approx(impulse.value, rel=1e-3)
    fraction = res["impulse.strong_fraction"]
    assert 0.0 <= fraction.value <= 1.0 and math.isfinite(fraction.error)
    check_paper_values(res["S"].value, res["T"].value)


def check_new_shape(tmp_path):
    stdout = run_example("new_shape.py", tmp_path)
    assert "contract checks passed" in stdout
    out = estimates(stdout)
    check_paper_values(out["S"][0], out["T"][0], nu=out["nu"][0])
    assert all(math.isfinite(out[k][1]) and out[k][1] > 0 for k in ("S", "T", "nu"))


def check_plot_results(tmp_path):
    import matplotlib.image

    run_example("plot_results.py", tmp_path)
    for kind in ("snapshot", "profiles", "series", "orientation"):
        image = matplotlib.image.imread(tmp_path / f"plot_results_quick_{kind}.png")
        assert image.shape[0] > 200 and image.shape[1] > 200
        assert np.ptp(image[..., :3]) > 0.5  # something is drawn on the white page
    # given a run file, it plots that one
    run_example("plot_results.py", tmp_path, "plot_results_quick.h5")


def check_shear_dumbbells(tmp_path):
    stdout = run_example("shear_dumbbells.py", tmp_path)
    values = [float(x) for x in re.findall(rf":\s+({NUMBER})$", stdout, re.MULTILINE)]
    assert len(values) == 3 and all(v > 0 and math.isfinite(v) for v in values)


def check_temperature_means(tmp_path):
    stdout = run_example("temperature_means.py", tmp_path)
    assert stdout.count("area fraction") == 2
    temperatures = [float(x) for x in re.findall(rf" T ({NUMBER}) \+-", stdout)]
    assert len(temperatures) == 6 and all(t > 0 for t in temperatures)


CHECKS = {"sweep.py": check_sweep, "custom_observable.py": check_custom_observable,
          "new_shape.py": check_new_shape, "plot_results.py": check_plot_results,
          "shear_dumbbells.py": check_shear_dumbbells,
          "temperature_means.py": check_temperature_means}


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example(name, tmp_path):
    CHECKS[name](tmp_path)
