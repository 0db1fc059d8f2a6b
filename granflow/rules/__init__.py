"""Collision rules: the abstract ``CollisionRule``, ``NormalRestitution``, ``TCModel``."""

from ..errors import ParameterError
from .base import CollisionRule, RuleKernels
from .normal_restitution import NormalRestitution
from .tc_model import TCModel


def from_dict(data):
    """Rebuild a built-in rule from ``CollisionRule.to_dict()`` output."""
    if data.get("type") == "NormalRestitution":
        return NormalRestitution(data["e"])
    if data.get("type") == "TCModel":
        return TCModel(from_dict(data["rule"]), data["contact_time"])
    raise ParameterError(f"unknown rule type {data.get('type')!r}")


__all__ = ["CollisionRule", "RuleKernels", "NormalRestitution", "TCModel", "from_dict"]
