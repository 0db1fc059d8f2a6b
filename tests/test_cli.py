"""The ``granflow`` command line: run, summary, snapshot, profiles and bad input (more
of it in test_cli_errors.py)."""

import json
import os
import shutil
import subprocess
import sys

import h5py
import pytest

import granflow as gf
from granflow import cli, config, plots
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
                 "mean translational kinetic energy per body (lab frame, so it includes "
                 "the mean shear flow; T is the fluctuation part)",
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
    (["run", "--shape", "cube"], "unknown shape type 'cube'"),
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


TINY_DISKS = ["--shape", "disk", "--n", "30", "--strain", "0.5", "--equilibrate", "0.2",
              "--area-fraction", "0.3", "--no-progress"]


@pytest.fixture(scope="module")
def disk_file(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("cli") / "disks.h5")
    assert main(["run", *TINY_DISKS, "--out", path]) == 0
    return path


def test_help_is_plain_text_and_run_help_gives_every_default(capsys):
    for argv in (["--help"], ["run", "--help"], ["summary", "--help"],
                 ["snapshot", "--help"], ["profiles", "--help"]):
        assert main(argv) == 0
        out = capsys.readouterr().out
        assert "``" not in out and ":class:" not in out and "**" not in out, argv
    main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for default in ("(default dumbbell)", "(default 1)", "(default 216)", "(default 0.5)",
                    "(default 0.8)", "(default 20)", "(default auto)", "(default 0.1)",
                    "(default none)"):
        assert default in text, default
    assert text.count("(default") == len(config.DEFAULTS)


def test_the_scene_line_is_readable_and_printed_before_the_run(monkeypatch, capsys):
    def interrupted(self, *args, **kwargs):
        print("the run starts")
        raise KeyboardInterrupt

    monkeypatch.setattr(gf.Simulation, "run", interrupted)
    assert main(["run", *TINY_DISKS, "--restitution", "0.37499999999999994"]) == 130
    lines = capsys.readouterr().out.splitlines()
    assert lines == ["scene: 30 disks, area fraction 0.3, e 0.375, Lees-Edwards shear "
                     "rate 1, seed 1", "the run starts"]


def test_describe_names_shape_rule_boundary_and_seed():
    cfg = config.merged({})
    assert config.describe(config.build_scene(cfg), 216, 0.5, 1) == (
        "216 dumbbells L/D 1, area fraction 0.5, e 0.8, Lees-Edwards shear rate 1, seed 1")
    scene = gf.Scene(gf.Disk(), gf.TCModel(gf.NormalRestitution(0.9), contact_time=1e-6),
                     gf.Periodic())
    assert config.describe(scene, 100, 0.7) == (
        "100 disks, area fraction 0.7, e 0.9 with the TC model (contact time 1e-06), "
        "periodic box without shear")


@pytest.mark.parametrize("cached, progress, shown", [
    (False, True, True), (None, True, True), (True, True, False), (False, False, False)])
def test_a_cold_start_says_that_it_compiles(cached, progress, shown, monkeypatch,
                                            capsys):
    def stop(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "loops_cached", lambda scene, n, melt: cached)
    monkeypatch.setattr(cli, "initial_state", stop)
    argv = ["run", *(a for a in TINY_DISKS if progress is False or a != "--no-progress")]
    assert main(argv) == 130
    err = capsys.readouterr().err
    assert ("about 10-30 s, once per machine; cached in" in err) is shown
    assert ("compiling the event loop" in err) is (shown and cached is False)


def test_loops_cached_tells_an_empty_cache_from_a_warm_one(disk_file, tmp_path):
    scene = config.build_scene(config.merged({"shape": "disk"}))
    assert cli.loops_cached(scene, 30, melt=True) is True
    probe = ("from granflow import cli, config\n"
             "scene = config.build_scene(config.merged({'shape': 'disk'}))\n"
             "print(cli.loops_cached(scene, 30, melt=True))\n")
    env = {**os.environ, "GRANFLOW_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                         text=True, check=True, timeout=300).stdout
    assert out == "False\n"


def test_summary_shows_the_scene_and_status(disk_file, capsys):
    assert main(["summary", disk_file]) == 0
    out = capsys.readouterr().out
    assert ("scene: 30 disks, area fraction 0.3, e 0.8, Lees-Edwards shear rate 1"
            in out)
    assert "measured strain: 0.5 of 0.5, after equilibrating for strain 0.2" in out
    assert "status: finished (stopped by strain)" in out
    assert "result" in out and "T " in out
    assert main(["summary", disk_file, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["scene"] == {"shape": gf.Disk().to_dict(),
                             "rule": gf.NormalRestitution(0.8).to_dict(),
                             "boundary": gf.LeesEdwards(1.0).to_dict()}
    assert data["n"] == 30 and data["area_fraction"] == pytest.approx(0.3)
    assert data["status"] == "finished" and "seed" in data
    assert data["T_err"] > 0 and data["strain"] == 0.5      # the keys it had before


def test_summary_tells_an_interrupted_run(disk_file, tmp_path, capsys):
    for phase, says in (("measure", "status: interrupted at measured strain 0.3 of 0.5 "
                                    "(continue with granflow run --resume --out {})"),
                        ("equilibrate", "status: interrupted while equilibrating, at "
                                        "strain 0.2 (continue with granflow run --resume "
                                        "--out {})")):
        path = str(tmp_path / f"{phase}.h5")
        shutil.copy(disk_file, path)
        with h5py.File(path, "r+") as f:        # as a run killed at that point left it
            info = json.loads(f.attrs["info"])
            info.update(phase=phase, strain=0.3)
            f.attrs["info"] = json.dumps(info)
            f.attrs["phase"] = phase
        assert main(["summary", path]) == 0
        assert says.format(path) in capsys.readouterr().out
        assert main(["summary", path, "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["status"] == "interrupted"


def test_figures_label_every_axis_with_units_and_name_the_scene(run_file, disk_file):
    fig = plots.snapshot(run_file)
    ax, bar = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x (D)", "y (D)")
    assert "degrees" in bar.get_ylabel()
    title = ax.get_title()
    assert ("32 dumbbells L/D 1, area fraction 0.4, e 0.8, Lees-Edwards shear rate 1"
            in title)
    assert "strain 3" in title and "measured 2" in title
    assert len(plots.snapshot(disk_file).axes) == 1     # disks: one colour, no colour bar
    for path, panels in ((run_file, 6), (disk_file, 5)):  # disks have no omega profile
        fig = plots.profiles(path)
        assert len(fig.axes) == panels
        for ax in fig.axes:
            assert "l_y" in ax.get_xlabel() and " D)" in ax.get_xlabel()
            assert ax.get_ylabel().endswith(")"), ax.get_ylabel()   # its units
        title = fig.get_suptitle()
        assert "area fraction" in title and "e 0.8" in title and "strain" in title


def test_the_run_says_why_it_is_not_steady_and_which_target_is_unmet(capsys):
    argv = ["run", "--shape", "disk", "--n", "40", "--area-fraction", "0.3",
            "--strain", "2", "--no-progress"]
    assert main([*argv, "--restitution", "1"]) == 0
    captured = capsys.readouterr()
    assert "granflow: warning: no steady state exists" in captured.err
    assert "NO steady state: no steady state exists: an elastic rule under shear" in \
        captured.out
    assert main([*argv, "--restitution", "0.7", "--target-error", "T=1e-9"]) == 0
    out = capsys.readouterr().out
    assert "stopped by strain (target error not met: T: " in out
