"""Study definitions beyond one product: a union of grids (``[[grid]]`` tables, as the
paper's study needs for dumbbells, disks and the scenes run with the TC model) and the
``contact_time`` scene key (the TC model around the normal restitution)."""

import math
import os

import pytest

import granflow as gf
from granflow import cli, config
from granflow import study as study_module
from granflow.observables.kinematics import restitution
from granflow.rules import NormalRestitution, TCModel

PAPER = os.path.join(os.path.dirname(__file__), "..", "examples", "paper")

UNION = """
[[grid]]
aspect = [0.5, 1.0]
area_fraction = [0.3, 0.5]
restitution = 0.9
[[grid]]
shape = "disk"
area_fraction = [0.3]
restitution = [0.9, 0.7]
[[grid]]
aspect = 1.0
area_fraction = 0.7
restitution = 0.6
contact_time = 1e-5
[run]
n = 40
strain = 2
seeds = 2
"""


def test_a_union_of_grids_runs_every_product_once(tmp_path):
    path = tmp_path / "union.toml"
    path.write_text(UNION)
    study = gf.Study.from_toml(path)
    scenes = sorted({r["scene"] for r in study.runs()})
    assert scenes == sorted([
        "phi0.3-ld0.5-e0.9-n40", "phi0.5-ld0.5-e0.9-n40", "phi0.3-ld1-e0.9-n40",
        "phi0.5-ld1-e0.9-n40", "disk-phi0.3-e0.9-n40", "disk-phi0.3-e0.7-n40",
        "phi0.7-ld1-e0.6-tc1e-05-n40"])
    assert len(study.runs()) == 2 * len(scenes)
    disk = next(r for r in study.runs() if r["scene"].startswith("disk"))
    assert disk["keys"]["aspect"] is None and disk["keys"]["contact_time"] is None
    tc = next(r for r in study.runs() if "tc" in r["scene"])
    assert config.build_scene(tc["cfg"]).rule == TCModel(NormalRestitution(0.6), 1e-5)


@pytest.mark.parametrize("text, words", [
    ("[[grid]]\narea_fraction = [0.3]\n[[grid]]\naspect = []\n",
     "aspect of grid 2 is an empty list"),
    ("[[grid]]\narea_fraction = [0.3]\n[[grid]]\nstrain = [2]\n", "strain in scene 2 is a run key"),
    ("[[grid]]\narea_fraction = [0.3, 0.3]\n", "are the same scene"),
    ("[[grid]]\narea_fraction = [0.3]\ncontact_time = [0]\n", "contact_time must be > 0"),
    ("[grid]\narea_fraction = [0.3]\n[[scene]]\narea_fraction = 0.4\n", "not both"),
])
def test_bad_grids_are_refused_naming_the_key(tmp_path, text, words):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(gf.ParameterError, match=words.replace("[", r"\[")):
        gf.Study.from_toml(path)


def test_contact_time_is_a_scene_key_with_a_flag():
    assert config.build_scene(config.merged({})).rule == NormalRestitution(0.8)
    cfg = config.merged({"contact_time": "1e-6", "restitution": 0.7})
    scene = config.build_scene(cfg)
    assert scene.rule == TCModel(NormalRestitution(0.7), 1e-6)
    assert "with the TC model (contact time 1e-06)" in config.describe(scene, 216, 0.5)
    args = cli._parser().parse_args(["run", "--contact-time", "1e-5"])
    assert cli._given(args) == {"contact_time": 1e-5}
    for bad in (0, -1e-5, "soon"):
        with pytest.raises(gf.ParameterError, match="contact_time"):
            config.merged({"contact_time": bad})


def test_resuming_refuses_another_contact_time():
    stored = config.build_scene(config.merged({"contact_time": 1e-5}))
    cfg = config.merged({"contact_time": 1e-6})
    why = config.scene_mismatch(cfg, {"contact_time": 1e-6}, stored, 216, 0.5)
    assert why and "TCModel" in why
    same = config.merged({"contact_time": 1e-5})
    assert config.scene_mismatch(same, {"contact_time": 1e-5}, stored, 216, 0.5) is None


def test_the_full_paper_study_file_is_the_papers_grid():
    study = gf.Study.from_toml(os.path.join(PAPER, "full.toml"))
    keys = [r["keys"] for r in study.runs()]
    scenes = {(k["area_fraction"], k["aspect"] or 0.0, k["restitution"]) for k in keys}
    phis = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    aspects = [0.0, 0.25, 0.5, 0.75, 1.0]
    es = [0.98, 0.95, 0.9, 0.8, 0.7, 0.6]
    assert scenes == {(p, a, e) for p in phis for a in aspects for e in es}
    assert len(study.configs) == 210 and len(study.seeds) >= 2
    assert all(k["n"] == 216 for k in keys)
    assert all(k["shape"] == "disk" for k in keys if k["aspect"] is None)
    # each run to its target: the mean of the seeds at S +- 0.005 and T +- 1 %
    root = math.sqrt(len(study.seeds))
    for cfg in study.configs:
        target = cfg["target_error"]
        assert target["T"] / root <= 0.01
        if cfg["shape"] == "disk":
            assert set(target) == {"T"}      # disks have no S: they stop on T alone
        else:
            assert target["S"] / root <= 0.005


def test_a_scene_left_out_of_the_study_leaves_its_table(tmp_path):
    """A study run again with a scene taken out (say, one since run with the TC model)
    keeps that scene's files in the folder but not in its table or status."""
    run = {"n": 40, "strain": 2.0, "equilibrate": 1.0}
    both = gf.Study({"area_fraction": [0.3, 0.5]}, run=run)
    both.run(tmp_path, workers=1, progress=False)
    one = gf.Study({"area_fraction": [0.3]}, run=run)
    results = one.run(tmp_path, workers=1, progress=False)
    assert [r["scene"] for r in results.rows] == ["phi0.3-ld1-e0.8-n40"]
    loaded = gf.load_study(tmp_path)
    assert [r["scene"] for r in loaded.rows] == ["phi0.3-ld1-e0.8-n40"]
    groups, _ = study_module.study_status(tmp_path)
    assert groups == {"done": ["phi0.3-ld1-e0.8-n40-seed1.h5"]}
    assert (tmp_path / "phi0.5-ld1-e0.8-n40-seed1.h5").exists()    # nothing deleted


def test_the_papers_ratios_know_the_restitution_inside_a_tc_model():
    """PaperRatios scales by 1 - e^2: within a TC model, e of the rule it wraps."""
    scene = config.build_scene(config.merged({"contact_time": 1e-5, "restitution": 0.7}))
    assert restitution(scene) == 0.7
    assert restitution(config.build_scene(config.merged({}))) == 0.8
