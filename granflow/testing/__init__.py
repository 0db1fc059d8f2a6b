"""Public testing helpers for granflow and its plugins.

``find_overlaps``; the contract checks ``check_rule_conservation``,
``check_shape_contact``, ``check_collision`` and ``brute_force_time_to_contact``
(``granflow.testing.contract``); hypothesis strategies in
``granflow.testing.strategies`` (import it explicitly: it needs hypothesis).
"""

from .contract import (brute_force_time_to_contact, check_collision,
                       check_rule_conservation, check_shape_contact, touching_pair)
from .overlaps import find_overlaps

__all__ = ["find_overlaps", "brute_force_time_to_contact", "check_collision",
           "check_rule_conservation", "check_shape_contact", "touching_pair"]
