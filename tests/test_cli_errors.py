"""The command line's error promise: every failure caused by the input is one line
"granflow: error: ..." on stderr and exit code 2, never a traceback; a closed stdout
ends the command quietly; an existing run file is never overwritten or left
half-written. Checked case by case and on random mixes of good and bad flags and scene
files (hypothesis)."""

import contextlib
import io
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import textwrap

import h5py
import pytest
from hypothesis import HealthCheck, event, given, settings, strategies as st

import granflow as gf
from granflow import cli, config
from granflow.cli import main

TINY = ["--shape", "disk", "--n", "30", "--strain", "0.5", "--equilibrate", "0.2",
        "--area-fraction", "0.3", "--no-progress"]


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("errors") / "exist.h5"
    assert main(["run", *TINY, "--out", str(path)]) == 0
    return str(path)


def one_line_error(capsys):
    err = capsys.readouterr().err
    assert err.startswith("granflow: error: "), err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("argv, says, never", [
    (["run", *TINY, "--seed", "-1"], ["seed must be an integer >= 0, got -1"], None),
    (["run", *TINY, "--aspect", "0.7"], ["aspect", "only to dumbbells"], None),
    (["run", *TINY, "--shear-rate", "1e-300"],
     ["shear_rate must be 0 or of magnitude 1e-06 to 1e+06", "T ~ (shear_rate D)^2"], None),
    (["run", *TINY[2:], "--aspect", "1e10"],
     ["too small for bodies of bounding radius 5e+09"], "centroid"),
    (["run", "{run}"], ["{run} is an HDF5 run file", "granflow run --resume --out {run}",
                        "granflow summary {run}"], None),
    (["run", *TINY, "--out", "{dir}/missing/x.h5"],
     ["cannot write", "{dir}/missing", "does not exist"], None),
    (["run", *TINY, "--out", "{dir}"], ["{dir} is a folder"], "continue"),
    (["run", *TINY, "--out", ""], ["out must be a file name"], None),
    (["run", *TINY, "--n", "100000000000"], ["needs about", "GB", "available"], None),
    (["run", *TINY, "--strain", "1e300"], ["memory"], None),
    (["run", "--resume", "--out", "{dir}"], ["{dir} is a folder, not a run file"], None),
    (["run", "--resume", "--out", "{run}", "--strain", "1e300"], ["memory"], None),
    (["summary", "{dir}"], ["{dir} is a folder, not a run file"], None),
    (["summary", "{dir}/nothing.h5"], ["{dir}/nothing.h5: no such file"], None),
    (["snapshot", "{run}", "-o", "{dir}/x.xyz"], ["'xyz'", "png", "svg"], None),
    (["profiles", "{run}", "-o", "{dir}/x"], ["no suffix", "png"], None),
    (["snapshot", "{run}", "-o", "{dir}/missing/x.png"], ["{dir}/missing"], None),
    (["--plugin", "granflow_no_such_plugin", "summary", "{run}"],
     ["cannot import plugin module 'granflow_no_such_plugin'"], None),
    (["summary", "{run}", "--plugin", "granflow_no_such_plugin"],
     ["cannot import plugin module 'granflow_no_such_plugin'"], None),
    (["run", "--bogus"], ["unrecognized arguments: --bogus"], None),
])
def test_bad_input_is_one_line_and_exit_code_2(argv, says, never, run_file, tmp_path,
                                               capsys):
    before = open(run_file, "rb").read()
    fill = {"{run}": run_file, "{dir}": str(tmp_path)}

    def filled(text):
        for key, value in fill.items():
            text = text.replace(key, value)
        return text

    assert main([filled(a) for a in argv]) == 2
    err = one_line_error(capsys)
    for text in says:
        assert filled(text) in err
    assert never is None or never not in err
    assert open(run_file, "rb").read() == before
    assert os.listdir(tmp_path) == []                 # nothing written, no folder made


def test_scene_file_errors_are_one_line(tmp_path, capsys):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"n = \xff\xfe\n")
    out_number = tmp_path / "out.toml"
    out_number.write_text("out = 5\n")
    for path, says in ((binary, "not UTF-8"), (out_number, "out must be a file name"),
                       (tmp_path, "is a folder, not a scene TOML file")):
        assert main(["run", str(path), *TINY]) == 2
        assert says in one_line_error(capsys)


def test_memory_is_estimated_before_anything_is_allocated(monkeypatch, capsys):
    def never(*args, **kwargs):
        raise AssertionError("initial_state was called")

    monkeypatch.setattr(cli, "initial_state", never)
    monkeypatch.setattr(cli, "available_memory", lambda: 1e9)
    argv = ["run", "--shape", "disk", "--n", "100000000", "--no-progress"]
    assert main(argv) == 2
    err = one_line_error(capsys)
    assert "100000000 bodies" in err and "1 GB available" in err
    scene = config.build_scene(config.merged({"shape": "disk"}))
    need = config.memory_needed(scene, 100_000_000, 0.5, 20.0, 0.1)
    assert 60e9 < need < 80e9        # measured about 0.6 KB per body, cells included


def test_corrupt_or_foreign_run_files_are_one_line_naming_the_file(run_file, tmp_path,
                                                                   capsys):
    data = open(run_file, "rb").read()
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(data[:len(data) // 2])
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"\x00" * 64)
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = [1, 2]
    stateless = tmp_path / "stateless.h5"
    shutil.copy(run_file, stateless)
    with h5py.File(stateless, "r+") as f:
        del f["state"]
    for path in (truncated, junk, foreign, stateless):
        for argv in (["summary", str(path)], ["snapshot", str(path), "-o",
                                               str(tmp_path / "s.png")],
                     ["profiles", str(path), "-o", str(tmp_path / "p.png")],
                     ["run", "--resume", "--out", str(path), "--no-progress"]):
            if path == stateless and argv[0] != "snapshot":
                continue                          # only the snapshot reads /state
            assert main(argv) == 2, argv
            assert str(path) in one_line_error(capsys)


def test_an_internal_error_still_shows_its_traceback(run_file, monkeypatch):
    def broken(path):
        raise RuntimeError("a bug")

    monkeypatch.setattr(cli, "load", broken)
    with pytest.raises(RuntimeError, match="a bug"):
        main(["summary", run_file])


@pytest.mark.parametrize("reader", ["head -1", "true"])
def test_a_closed_stdout_ends_the_command_quietly(reader, tmp_path):
    command = shlex.join([sys.executable, "-m", "granflow.cli", "run", *TINY])
    proc = subprocess.run(["bash", "-c", f"{command} | {reader}; exit ${{PIPESTATUS[0]}}"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert proc.stderr == ""
    assert proc.returncode == cli.EXIT_BROKEN_PIPE
    if reader == "head -1":
        assert proc.stdout == ("scene: 30 disks, area fraction 0.3, e 0.8, Lees-Edwards "
                               "shear rate 1, seed 1\n")


def test_plugin_modules_are_imported_before_the_file_is_read(tmp_path):
    """A rule of a plugin module, written to a run file, read back in fresh processes:
    refused with a clear line without --plugin, read with it (before or after the
    command)."""
    (tmp_path / "softer_plugin.py").write_text(textwrap.dedent('''
        import granflow as gf


        @gf.register
        class SofterRestitution(gf.NormalRestitution):
            def to_dict(self):
                return {"type": "SofterRestitution", "e": self.e}
    '''))
    path = tmp_path / "plugin.h5"
    write = textwrap.dedent(f'''
        import granflow as gf
        from softer_plugin import SofterRestitution
        scene = gf.Scene(gf.Disk(), SofterRestitution(0.8), gf.LeesEdwards(1.0))
        sim = gf.Simulation(scene, gf.initial_state(scene, 30, 0.3, seed=1))
        sim.run(strain=0.5, equilibrate=0.2, out={str(path)!r}, progress=False)
    ''')
    subprocess.run([sys.executable, "-c", write], cwd=tmp_path, check=True, timeout=600)

    def granflow(*argv):
        return subprocess.run([sys.executable, "-m", "granflow.cli", *argv],
                              capture_output=True, text=True, cwd=tmp_path, timeout=600)

    refused = granflow("summary", str(path))
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1
    assert "unknown rule type 'SofterRestitution'" in refused.stderr
    for argv in (["--plugin", "softer_plugin", "summary", str(path)],
                 ["summary", str(path), "--plugin", "softer_plugin"]):
        read = granflow(*argv)
        assert read.returncode == 0, read.stderr
        assert "SofterRestitution(e 0.8)" in read.stdout


def test_a_plugin_that_fails_to_import_is_one_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "broken_plugin.py").write_text("raise RuntimeError('not today')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(["--plugin", "broken_plugin", "summary", "x.h5"]) == 2
    err = one_line_error(capsys)
    assert "broken_plugin" in err and "RuntimeError: not today" in err


# -- random mixes of good and bad input --------------------------------------------------

GOOD = {"shape": ["disk", "dumbbell"], "aspect": [1.0, 0.5], "n": [30, 36],
        "area_fraction": [0.3, 0.25], "restitution": [0.8, 0.9], "shear_rate": [1.0, 0.5],
        "strain": [0.5, 0.3], "equilibrate": [0.2, 0], "sample_every": [0.1, 0.15],
        "seed": [0, 7], "target_error": ["T=0.5"]}
BAD = {"shape": ["cube", "", "Disk"], "aspect": [-1, "x", "nan"],
       "n": [1, 0, -3, 2.5, "x", "nan", 10 ** 12],
       "area_fraction": [0, 1, 1.5, -0.2, "nan", "inf", "x", 0.97, 1e-300],
       "restitution": [0, 1.5, -1, "nan", "x"], "shear_rate": ["nan", "inf", "x", 1e-300, -1e7],
       "strain": [0, -1, "nan", "inf", "x", 1e300],
       "equilibrate": ["soon", -1, "nan", "inf", ""],
       "sample_every": [0, -0.1, 5, "nan", "x"], "seed": [-1, 1.5, "x"],
       "target_error": ["S", "T=x", "nonsense=1", "T=-1", "T=nan", "=1"]}
TOML_ONLY_BAD = [[1, 2], True, {"a": 1}]
FILLED = {"n": 30, "strain": 0.5, "equilibrate": 0.2}   # keep every run tiny


def toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value).replace("e+", "e")
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    if value in ("nan", "inf"):
        return value                              # TOML's own nan and inf
    return json.dumps(value)


@st.composite
def command_lines(draw):
    """A run command line as parts: good flags and scene keys, a few bad values among
    them (a key's own bad values, another key's, or any short text), a scene file and
    an out file that may be wrong, --resume now and then."""
    layers = {"flags": {}, "toml": {}}
    scene = draw(st.sampled_from([None, None, None, "toml", "toml", "toml", "toml",
                                  "missing", "folder", "run file", "junk", "binary"]))
    places = ["flags", "toml"] if scene == "toml" else ["flags"]
    for key in draw(st.lists(st.sampled_from(sorted(GOOD)), max_size=5, unique=True)):
        layers[draw(st.sampled_from(places))][key] = draw(st.sampled_from(GOOD[key]))
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 1, 2]))):
        place = draw(st.sampled_from(places))
        key = draw(st.sampled_from(sorted(GOOD)))
        extra = TOML_ONLY_BAD if place == "toml" else []
        layers[place][key] = draw(st.one_of(
            st.sampled_from(BAD[key] + extra),
            st.sampled_from([v for vs in (*GOOD.values(), *BAD.values()) for v in vs]),
            st.text(max_size=4)))
    for key, value in FILLED.items():
        if key not in layers["flags"] and key not in layers["toml"]:
            layers["flags"][key] = value
    out = draw(st.sampled_from([None, None, "new", "new", "new", "existing", "folder",
                                "missing folder", "junk", ""]))
    return {"flags": layers["flags"], "scene": scene, "toml": layers["toml"], "out": out,
            "out_in_toml": scene == "toml" and draw(st.booleans()),
            "resume": draw(st.integers(0, 4)) == 0, "progress": draw(st.booleans())}


def files_of(folder):
    return sorted(os.listdir(folder))


@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(case=command_lines())
def test_random_command_lines_exit_0_or_2_and_keep_run_files_whole(case, run_file):
    with tempfile.TemporaryDirectory() as tmp:
        existing = os.path.join(tmp, "existing.h5")
        shutil.copy(run_file, existing)
        junk = os.path.join(tmp, "junk.h5")
        with open(junk, "wb") as f:
            f.write(b"not a run file")
        os.mkdir(os.path.join(tmp, "folder"))
        stamps = {p: (open(p, "rb").read(), os.stat(p).st_mtime_ns)
                  for p in (existing, junk)}
        new = os.path.join(tmp, "new.h5")
        out = {None: None, "new": new, "existing": existing,
               "folder": os.path.join(tmp, "folder"),
               "missing folder": os.path.join(tmp, "no", "x.h5"), "junk": junk,
               "": ""}[case["out"]]
        toml = dict(case["toml"])
        argv = ["run"]
        if out is not None:
            if case["out_in_toml"]:
                toml["out"] = out
            else:
                argv += ["--out", out]
        scene = {None: None, "missing": os.path.join(tmp, "missing.toml"),
                 "folder": os.path.join(tmp, "folder"), "run file": existing,
                 "junk": os.path.join(tmp, "junk.toml"),
                 "binary": os.path.join(tmp, "binary.toml"),
                 "toml": os.path.join(tmp, "scene.toml")}[case["scene"]]
        if case["scene"] == "toml":
            with open(scene, "w") as f:
                f.write("".join(f"{k} = {toml_value(v)}\n" for k, v in toml.items()))
        elif case["scene"] == "junk":
            with open(scene, "w") as f:
                f.write("n = = 3\n[[")
        elif case["scene"] == "binary":
            with open(scene, "wb") as f:
                f.write(b"\xff\xfe\x00n = 3")
        if scene is not None:
            argv.append(scene)
        for key, value in case["flags"].items():
            argv += [f"--{key.replace('_', '-')}", str(value)]
        if case["resume"]:
            argv.append("--resume")
        if not case["progress"]:
            argv.append("--no-progress")

        stdout, stderr = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            code = main(argv)
        err = stderr.getvalue()
        event(f"exit code {code}")
        assert code in (0, 2), (argv, err)
        assert "Traceback" not in err, (argv, err)
        if code == 2:
            errors = [line for line in err.splitlines()
                      if line.startswith("granflow: error: ")]
            assert len(errors) == 1 and err.endswith(errors[0] + "\n"), (argv, err)
        continued = case["resume"] and code == 0 and out == existing
        for path, (data, mtime) in stamps.items():
            if continued and path == existing:
                gf.load(path)                      # continued: rewritten whole
            else:
                assert open(path, "rb").read() == data, (argv, path)
                assert os.stat(path).st_mtime_ns == mtime, (argv, path)
        if os.path.exists(new):
            gf.load(new)                           # a new file is a whole run file
        assert not [f for f in files_of(tmp) if f.endswith(".tmp")], (argv, files_of(tmp))
