"""Public testing helpers for granflow and its plugins.

The contract kit (``granflow.testing.suites``, docs/extending.md): pytest base
classes ``ShapeContract``, ``RuleContract``, ``BoundaryContract`` and
``ObservableContract`` that run granflow's contract on one component in one line,
``class TestMine(RuleContract): rule = MyRule(0.8)``, and the hypothesis
``strategies`` they draw from (hypothesis, a dependency of granflow).

``find_overlaps``; the contract checks ``check_rule_conservation``,
``check_shape_contact``, ``check_collision`` (conservation and the rule's declared
law) and ``brute_force_time_to_contact``, and the restitution law on a run's
collision log, ``check_logged_restitution`` with ``since_previous``
(``granflow.testing.contract``).
"""

from .contract import (brute_force_time_to_contact, check_collision,
                       check_logged_restitution, check_rule_conservation,
                       check_shape_contact, restitution_energy_lost, since_previous,
                       touching_pair)
from .overlaps import find_overlaps

__all__ = ["find_overlaps", "brute_force_time_to_contact", "check_collision",
           "check_logged_restitution", "check_rule_conservation", "check_shape_contact",
           "restitution_energy_lost", "since_previous", "touching_pair",
           "BoundaryContract", "ObservableContract", "RuleContract", "ShapeContract",
           "strategies"]

from . import strategies
from .suites import BoundaryContract, ObservableContract, RuleContract, ShapeContract
