"""``CollisionFrequency``: nu, collisions per body per unit time (paper section 3.3).

Per interval of length t with K collisions among N bodies, nu = 2 K / (N t): each
collision counts for both partners (the convention of the Enskog frequency in
REFERENCES.md).
"""

import attrs

from .base import RATE, Observable
from .collisional import collision_frequency


@attrs.define(eq=False, slots=False)
class CollisionFrequency(Observable):
    """nu from the collision log."""

    name = "collision_frequency"
    needs = "log"
    units = {"nu": RATE}
    published = {"nu": "collisions per body per unit time"}

    def collisions(self, log, duration):
        super().collisions(log, duration)
        self._record(nu=collision_frequency(log, self.n, duration))
