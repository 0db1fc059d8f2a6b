"""The ``granflow`` command line: run, summary, snapshot, profiles and bad input."""

import json
import os

import pytest

import granflow as gf
from granflow import config
from granflow.cli import main

SMALL = ["--n", "32", "--area-fraction", "0.4", "--strain", "2", "--equilibrate", "1",
         "--no-progress"]
KEYS = ("S", "S_err", "theta_p", "T", "T_err", "Tx", "Ty", "Tw", "nu", "p", "sxx", "syy",
        "sxy", "syx", "sxy_over_p", "N1_over_p", "omega_mean", "dissipation",
        "energy_balance", "collisions", "strain", "wall_s")
DOCS = os.path.join(os.path.dirname(__file__), "..", "docs")


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("cli") / "run.h5")
    assert main(["run", *SMALL, "--out", path]) == 0
    return path


def test_run_prints_the_promised_lines_and_the_summary(run_file, capsys):
    path = run_file.replace("run.h5", "again.h5")
    assert main(["run", *SMALL, "--out", path]) == 0
    out = capsys.readouterr().out
    for text in ("collisions:", "collisions per second:",
                 "mean translational kinetic energy per body",
                 "mean rotational kinetic energy per body", "energy_balance", "wrote"):
        assert text in out


def test_summary_json_has_every_key_and_an_error_for_every_result(run_file, capsys):
    assert main(["summary", run_file, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in KEYS:
        assert key in data, key
    for name in gf.load(run_file):
        assert f"{name}_err" in data
    assert data["strain"] == 2.0
    assert main(["summary", run_file]) == 0
    assert "S " in capsys.readouterr().out


def test_snapshot_and_profiles_write_png_files(run_file, tmp_path):
    # matplotlib comes with the plot extra that README and CI install
    for command in ("snapshot", "profiles"):
        out = tmp_path / f"{command}.png"
        assert main([command, run_file, "-o", str(out)]) == 0
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_resume_continues_the_file_and_checks_its_scene(run_file, capsys):
    path = run_file.replace("run.h5", "resumed.h5")
    assert main(["run", *SMALL, "--out", path]) == 0
    assert main(["run", "--resume", "--out", path, "--strain", "3", "--no-progress",
                 "--n", "32"]) == 0
    assert gf.load(path).info["strain"] == pytest.approx(3.0)
    before = open(path, "rb").read()
    capsys.readouterr()
    assert main(["run", "--resume", "--out", path, "--restitution", "0.9"]) == 2
    err = capsys.readouterr().err
    assert "another scene" in err and err.count("\n") == 1
    assert open(path, "rb").read() == before             # nothing written is lost


def test_scene_toml_from_docs_and_its_keys(tmp_path, capsys):
    cfg = config.merged(config.read_toml(os.path.join(DOCS, "scene.toml")))
    assert cfg["n"] == 216 and cfg["shape"] == "dumbbell"
    toml = tmp_path / "small.toml"
    toml.write_text('n = 32\narea_fraction = 0.4\nstrain = 1\nequilibrate = 0\n'
                    f'out = "{tmp_path / "t.h5"}"\ntarget_error = {{T = 0.5}}\n')
    assert main(["run", str(toml), "--no-progress"]) == 0
    assert gf.load(tmp_path / "t.h5").info["samples"] <= 10


@pytest.mark.parametrize("argv, message", [
    (["run", "--bogus"], "unrecognized arguments"),
    (["run", "--shape", "cube"], "invalid choice"),
    (["run", "--aspect", "x"], "invalid float"),
    (["run", "--area-fraction", "1.5"], "area_fraction"),
    (["run", "--n", "1"], "n must be"),
    (["run", "--restitution", "1.5"], "restitution"),
    (["run", "--strain", "-1"], "strain"),
    (["run", "--equilibrate", "soon"], "equilibrate"),
    (["run", "--target-error", "S"], "NAME=ERROR"),
    (["run", "--target-error", "nonsense=1"], "does not measure"),
    (["run", "--resume"], "--resume needs --out"),
    (["run", "--resume", "--out", "missing.h5"], "no such file"),
    (["run", "missing.toml"], "no such file"),
    (["summary", "missing.h5"], "no such file"),
    (["snapshot", "missing.h5", "-o", "x.png"], "no such file"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_is_one_line_and_exit_code_2(argv, message, capsys, tmp_path,
                                               monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_files_and_keys_exit_2(run_file, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("n = 32\ncolour = 'red'\n")
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"\x00" * 64)
    for argv, message in ((["run", str(bad)], "unknown key"),
                          (["summary", str(junk)], "not a readable HDF5"),
                          (["run", "--out", run_file], "exists")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
