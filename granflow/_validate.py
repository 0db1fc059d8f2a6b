"""Small checks shared by the components' constructors (clear messages, no asserts)."""

import math

import numpy as np

from .errors import ParameterError


def finite(name, value, hint=""):
    """Return ``value`` as a float, or raise ParameterError if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}. {hint}".strip()) from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be finite, got {value!r}. {hint}".strip())
    return x


def positive(name, value, hint=""):
    """Return ``value`` as a float > 0, or raise ParameterError."""
    x = finite(name, value, hint)
    if x <= 0.0:
        raise ParameterError(f"{name} must be > 0, got {value!r}. {hint}".strip())
    return x


def non_negative(name, value, hint=""):
    """Return ``value`` as a float >= 0, or raise ParameterError."""
    x = finite(name, value, hint)
    if x < 0.0:
        raise ParameterError(f"{name} must be >= 0, got {value!r}. {hint}".strip())
    return x


def non_negative_integer(name, value, hint=""):
    """int(value) if it is an integer >= 0, else ParameterError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ParameterError(f"{name} must be an integer >= 0, got {value!r}{hint}")
    return int(value)
