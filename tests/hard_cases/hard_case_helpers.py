"""Shared helpers of the hard-case suite: ``run_isolated`` (tests/test_errors.py's
helper: code in a fresh interpreter with a timeout, so a hang in compiled code becomes
a failure) and small scene builders.

A module of its own rather than ``conftest``: test modules that did ``from conftest
import ...`` got whichever ``conftest`` pytest imported last (the plugin's, when
``tests/hard_cases`` and ``plugins/velocity_restitution`` were collected in one run)."""

import importlib.util
from pathlib import Path

import numpy as np

import granflow as gf

_spec = importlib.util.spec_from_file_location(
    "granflow_tests_errors", Path(__file__).parent.parent / "test_errors.py")
_errors = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_errors)
run_isolated = _errors._run_isolated

EPS = np.finfo(float).eps


def scene(shape, e=1.0, boundary=None):
    return gf.Scene(shape, gf.NormalRestitution(e), boundary or gf.Periodic())


def energy(scene_, state):
    return float(sum(state.kinetic_energy(scene_.shape)))


def momentum(scene_, state):
    return state.velocities.sum(axis=0) * scene_.shape.mass
