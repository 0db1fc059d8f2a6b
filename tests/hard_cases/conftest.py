"""Fixtures of the hard-case suite (the helpers themselves are in hard_case_helpers.py)."""

import pytest

from hard_case_helpers import run_isolated


@pytest.fixture
def isolated():
    return run_isolated
