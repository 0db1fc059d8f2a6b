"""``granflow bench accuracy``: a miniature sweep end to end (records, tables, plot,
the generated part of the markdown file) and its argument errors."""

import json
import math
import pathlib

import pytest

from granflow.bench import accuracy as acc
from granflow.cli import main
from granflow.errors import GranflowError


@pytest.fixture(scope="module")
def records():
    # 60 bodies (box 14 D, above the 6 bounding radii a side), strains of a few units:
    # seconds of simulation, the rest is compiling the Retrospective and TCModel loops
    scene = acc._scene_spec(0.3, 1.0, 0.8, 2.0, 4.0)
    dense = acc._scene_spec(0.7, 1.0, 0.6, 1.0, 0.0)
    return acc.measure(n=60, scenes=[scene], dt_fractions=(0.5,), tc_scenes=[dense],
                       tc_times=(1e-4,), emit=lambda r: None)


def test_sections_and_their_contents(records):
    sections = [r["section"] for r in records]
    assert sections == ["reference", "sweep", "sweep", "target", "tc", "tc"]
    ref = records[0]
    tau = 1.0 / ref["values"]["nu"][0]
    for r in records[1:3]:
        assert r["integrator"] == "Retrospective" and r["dt"] == pytest.approx(0.5 * tau)
        assert math.isclose(r["strain"], 2.0)
        for name in acc.RESULTS:
            d, s = r["errors"][name]
            assert math.isfinite(d) and s > 0.0
        assert r["counters"]["steps"] > 0 and r["collisions"] > 0
    assert {r["adaptive"] for r in records[1:3]} == {True, False}
    fixed = next(r for r in records[1:3] if not r["adaptive"])
    assert fixed["counters"]["halvings"] == 0
    target = records[3]
    assert target["values"]["S"][1] <= acc.TARGET["S"]
    assert target["values"]["T"][1] <= acc.TARGET["T"] * target["values"]["T"][0]
    assert [r["contact_time"] for r in records[4:]] == [None, 1e-4]
    for r in records:
        assert r["cpu_s"] > 0.0 and r["speed"] > 0.0 and r["n"] == 60


def test_lines_name_every_run(records):
    lines = [acc.line(r) for r in records]
    assert "halving" in lines[1] + lines[2] and "fixed" in lines[1] + lines[2]
    assert "strain" in lines[3] and "contact_time 0.0001" in lines[5]


def test_write_keeps_the_text_around_the_generated_part(records, tmp_path):
    prefix = tmp_path / "docs" / "accuracy"
    md, png, js = acc.write(records, prefix, "granflow bench accuracy --out x")
    text = md.read_text()
    assert acc.MD_BEGIN in text and acc.MD_END in text
    assert "### Retrospective against the reference" in text and "N = 60" in text
    assert png.stat().st_size > 10_000
    assert len(json.loads(js.read_text())) == len(records)
    md.write_text("# Title\n\nconclusions before\n\n" + text[text.index(acc.MD_BEGIN):]
                  + "\nconclusions after\n")
    acc.write(records[:1], prefix, "again")
    again = md.read_text()
    assert again.startswith("# Title\n\nconclusions before\n\n")
    assert again.rstrip().endswith("conclusions after")
    assert "Made by `again`" in again and "Made by `granflow" not in again
    md.write_text("only " + acc.MD_BEGIN)
    with pytest.raises(GranflowError, match="only one of the generated-part markers"):
        acc.write(records, prefix, "broken")


@pytest.mark.parametrize("argv", [["bench", "accuracy", "--case", "x"],
                                  ["bench", "accuracy", "--compare-c"],
                                  ["bench", "--out", "x"]])
def test_flags_of_the_other_bench_exit_2(argv, capsys):
    assert main(argv) == 2
    assert capsys.readouterr().err.startswith("granflow: error:")


def test_a_run_past_its_cpu_budget_stops_at_the_next_piece():
    import granflow as gf

    spec = acc._scene_spec(0.3, 1.0, 0.8, 5.0, 0.0)
    runner = acc._Runner(n=60, budget=0.0)
    scene = acc._scene(gf, spec)
    r = runner.run(scene, runner.base_state(scene, 0.3), gf.EventDriven(), spec["strain"])
    assert r["over_budget"] and math.isclose(r["strain"], acc.BUDGET_PIECE)
    assert "CPU budget spent" in acc.line(dict(r, section="reference", scene="s",
                                               integrator="EventDriven"))


def test_the_speed_against_error_figure_is_drawn_from_the_stored_records(tmp_path):
    stored = json.loads((pathlib.Path(__file__).parents[1] / "docs" / "accuracy.json")
                        .read_text())
    records = stored["records"] if isinstance(stored, dict) else stored
    acc.plot(records, tmp_path / "acc.png")
    assert (tmp_path / "acc.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
