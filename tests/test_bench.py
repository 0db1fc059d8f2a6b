"""``granflow bench``: one tiny case end to end (JSON keys), its error exits, and the
paired growth measurement of ``granflow bench growth`` on tiny sizes."""

import json

import numpy as np
import pytest

from granflow import bench
from granflow.bench import growth as bench_growth, speed
from granflow.cli import main
from granflow.errors import GranflowError

SPEC_KEYS = {"case", "shape", "aspect", "boundary", "restitution", "area_fraction", "n",
             "collisions", "wall_s", "collisions_per_s", "peak_memory_mb", "compile_s",
             "cached_start_s"}


def test_tiny_case_prints_one_json_line_with_the_spec_keys(capsys):
    # the sheared disk case needs no recording loop: one cold compile, about 10 s
    assert main(["bench", "--json", "--case", "disk-le-e0.8-N1000", "--seconds", "0.2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1
    result = json.loads(lines[0])
    assert SPEC_KEYS <= set(result)
    assert result["boundary"] == "lees-edwards" and result["n"] == 1000
    assert result["collisions"] > 0 and result["collisions_per_s"] > 0
    assert result["compile_s"] > 0 and result["cached_start_s"] > 0
    assert result["events_per_collision"] >= 1.0
    assert 10 < result["peak_memory_mb"] < 10_000


def test_case_names_and_boundaries():
    names = [c["case"] for c in speed.CASES]
    assert len(names) == len(set(names))
    assert {c["boundary"] for c in speed.CASES} == {"periodic", "lees-edwards"}
    assert max(c["n"] for c in speed.CASES) == 1_000_000


def test_missing_yardstick_exits_2_with_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("GRANFLOW_YARDSTICK", str(tmp_path / "absent"))
    assert main(["bench", "--compare-c", "--quick"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "yardstick not found" in err[0]


def test_compare_c_adds_the_neighbour_list_code_on_periodic_cases(tmp_path):
    """A stand-in run.sh answers 1e6 collisions/s from the cell code and 2e6 from the
    neighbour-list code (algo=nl), and records the arguments it was given."""
    calls = tmp_path / "calls"
    script = tmp_path / "run.sh"
    script.write_text(
        f'echo "$@" >> {calls}\n'
        'rate=1000000; case " $* " in *" algo=nl "*) rate=2000000;; esac\n'
        'echo "{\\"coll_per_s\\": $rate, \\"events\\": 16, \\"collisions\\": 10}"\n')
    result = {"collisions_per_s": 5e5, "collisions": 1e6}
    dumbbells = next(c for c in speed.CASES if c["shape"] != "disk")
    out = speed._compare_c(script, dumbbells, result)
    assert out["ratio_to_c"] == 0.5 and out["ratio_to_c_nl"] == 0.25
    assert "bc=periodic" in calls.read_text().splitlines()[1]
    assert "ratio 0.250" in speed._line({**dict(dumbbells, collisions=1e6, wall_s=1.0,
                                                 collisions_per_s=5e5,
                                                 events_per_collision=2.0,
                                                 peak_memory_mb=100.0,
                                                 memory_per_particle_kb=1.0,
                                                 compile_s=1.0, cached_start_s=0.1),
                                         **out})
    sheared = next(c for c in speed.CASES if c["boundary"] == "lees-edwards"
                   and c["shape"] == "disk")
    assert "ratio_to_c_nl" not in speed._compare_c(script, sheared, result)  # no LE in nl


@pytest.mark.parametrize("argv", [["--case", "nope"], ["--seconds", "0"]])
def test_bad_arguments_exit_2(argv, capsys):
    assert main(["bench", *argv]) == 2
    assert capsys.readouterr().err.startswith("granflow: error:")


def test_timed_chunks_settle_at_the_chunk_wall_time(monkeypatch):
    # a fake simulation on a fake clock: advancing dt takes 3 dt seconds of "wall time";
    # from a first chunk 100x too short, chunks grow (at most 2x each) to CHUNK_WALL_S
    clock = [0.0]
    monkeypatch.setattr(speed.time, "perf_counter", lambda: clock[0])

    class Sim:
        chunks = []

        def advance(self, dt, record):
            self.chunks.append(dt)
            clock[0] += 3.0 * dt

    sim = Sim()
    wall, sim_time = speed._advance_for(sim, 10.0, False, speed.CHUNK_WALL_S / 300.0)
    assert wall == pytest.approx(3.0 * sim_time) and wall >= 10.0
    assert sim.chunks[1] == pytest.approx(2.0 * sim.chunks[0])
    assert all(b <= 2.0 * a * (1 + 1e-12) for a, b in zip(sim.chunks, sim.chunks[1:]))
    assert sim.chunks[-1] * 3.0 == pytest.approx(speed.CHUNK_WALL_S)
    assert len(sim.chunks) <= 7 + 10.0 / speed.CHUNK_WALL_S


def test_growth_pairs_rounds_of_both_sizes_in_one_process():
    # tiny sizes, short chunks: the keys, the per-round ratios and their summaries
    r = bench_growth.measure(200, 800, rounds=3, chunk_cpu_s=0.05, progress=None)
    assert r["n_small"] == 200 and r["n_large"] == 800 and r["rounds"] == 3
    small, large = np.array(r["us_small_rounds"]), np.array(r["us_large_rounds"])
    assert len(small) == len(large) == 3 and np.all(small > 0) and np.all(large > 0)
    ratio = large / small
    assert r["growth"] == pytest.approx(np.median(ratio))
    assert r["growth_min"] <= r["growth"] <= r["growth_max"]
    assert r["growth_mean"] == pytest.approx(ratio.mean())
    assert r["growth_sem"] == pytest.approx(ratio.std(ddof=1) / np.sqrt(3))
    assert r["us_per_collision_small"] == pytest.approx(np.median(small))
    json.dumps(r)  # JSON-able


@pytest.mark.parametrize("argv", [["growth", "--case", "disk-le-e0.8-N1000"],
                                  ["growth", "--seconds", "1"], ["growth", "--out", "x"]])
def test_growth_refuses_the_speed_bench_flags(argv, capsys):
    assert main(["bench", *argv]) == 2
    assert "do not apply to granflow bench growth" in capsys.readouterr().err


def test_growth_refuses_sizes_out_of_order_and_a_single_round():
    with pytest.raises(GranflowError, match="n_small < n_large"):
        bench_growth.measure(1000, 1000, rounds=2)
    with pytest.raises(GranflowError, match="rounds >= 2"):
        bench_growth.measure(100, 1000, rounds=1)
