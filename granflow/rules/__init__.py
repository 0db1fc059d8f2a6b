"""Collision rules: the abstract ``CollisionRule``, ``NormalRestitution``, ``TCModel``."""

from ..registry import rebuild, register
from .base import CollisionRule, RuleKernels
from .normal_restitution import NormalRestitution
from .tc_model import TCModel


for _cls in (NormalRestitution, TCModel):
    register(_cls)


def from_dict(data):
    """Rebuild a rule from ``CollisionRule.to_dict()`` output (a built-in one or a
    registered plugin's: ``granflow.registry.rebuild``)."""
    return rebuild("rule", data)


__all__ = ["CollisionRule", "RuleKernels", "NormalRestitution", "TCModel", "from_dict"]
