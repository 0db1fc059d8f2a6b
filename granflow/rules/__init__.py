"""Collision rules: the abstract ``CollisionRule`` and ``NormalRestitution``."""

from ..errors import ParameterError
from .base import CollisionRule, RuleKernels
from .normal_restitution import NormalRestitution


def from_dict(data):
    """Rebuild a built-in rule from ``CollisionRule.to_dict()`` output."""
    if data.get("type") == "NormalRestitution":
        return NormalRestitution(data["e"])
    raise ParameterError(f"unknown rule type {data.get('type')!r}")


__all__ = ["CollisionRule", "RuleKernels", "NormalRestitution", "from_dict"]
