"""``Dissipation``: Gamma, the energy lost in collisions per unit area and time.

Per interval of length t, Gamma = sum(energy_lost) / (A t), A = lx ly. In steady shear
it equals the shear work (``EnergyBalance``). The paper's scaled rates D' and D''
(section 3.5) are derived ratios and live in ``PaperRatios``.
"""

import attrs

from .base import DISSIPATION, Observable
from .shared import ensure


@attrs.define(eq=False, slots=False)
class Dissipation(Observable):
    """Gamma from the collision log."""

    name = "dissipation"
    needs = "log"
    units = {"dissipation": DISSIPATION}
    published = {"dissipation": "energy lost in collisions per area and time, Gamma"}
    renamed_series = {"Gamma": "dissipation"}

    def collisions(self, log, duration, shared=None):
        super().collisions(log, duration)
        shared = ensure(shared, self.scene, log=log, duration=duration)
        self._record(dissipation=shared.dissipation_rate(self.area))
