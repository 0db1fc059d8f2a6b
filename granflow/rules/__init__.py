"""Collision rules: the abstract ``CollisionRule``, ``NormalRestitution``, ``TCModel``."""

from ..registry import rebuild
from .base import CollisionRule, RuleKernels
from .normal_restitution import NormalRestitution
from .tc_model import TCModel


def from_dict(data):
    """Rebuild a rule from ``CollisionRule.to_dict()`` output (a built-in one, or a
    plugin's: ``granflow.registry``)."""
    if data.get("type") == "NormalRestitution":
        return NormalRestitution(data["e"])
    if data.get("type") == "TCModel":
        return TCModel(from_dict(data["rule"]), data["contact_time"])
    return rebuild("rule", data, ("NormalRestitution", "TCModel"))


__all__ = ["CollisionRule", "RuleKernels", "NormalRestitution", "TCModel", "from_dict"]
