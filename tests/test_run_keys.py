"""One description of the run keys (``config.RUN_KEYS``): the command-line flags, the
scene-file checks and docs/scene.toml all follow it."""

import pathlib

import pytest

from granflow import cli, config
from granflow.errors import ParameterError

DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"


def test_docs_scene_toml_is_generated_from_the_keys():
    assert (DOCS / "scene.toml").read_text() == config.scene_toml(), (
        "docs/scene.toml is out of date: regenerate it with python -c \"from granflow "
        "import config; open('docs/scene.toml', 'w').write(config.scene_toml())\"")


def test_docs_scene_toml_is_the_default_configuration():
    path = DOCS / "scene.toml"
    assert config.merged(config.read_toml(path)) == config.merged({})
    assert set(config.read_toml(path)) == {k.name for k in config.RUN_KEYS
                                           if k.default is not None}


def test_every_key_is_a_flag_with_its_default_in_the_help(capsys):
    parser = cli._parser()
    with pytest.raises(SystemExit):
        parser.parse_args(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for key in config.RUN_KEYS:
        assert key.flag in text
        assert f"(default {key.shown_default()})" in text


def test_flags_give_the_keys_they_name():
    args = cli._parser().parse_args(
        ["run", "--area-fraction", "0.3", "--n", "50", "--equilibrate", "2",
         "--target-error", "T=0.1"])
    assert cli._given(args) == {"area_fraction": 0.3, "n": 50, "equilibrate": "2",
                                "target_error": "T=0.1"}
    cfg = config.merged(cli._given(args))
    assert cfg["equilibrate"] == 2.0 and cfg["target_error"] == {"T": 0.1}


def test_a_scene_file_with_an_unknown_key_names_it(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("area_fracton = 0.3\n")
    with pytest.raises(ParameterError, match="unknown key.*area_fracton"):
        config.read_toml(path)
