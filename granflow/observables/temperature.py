"""``GranularTemperature``: T_x, T_y, T_omega and T (paper section 3.2).

Per snapshot, with the peculiar velocities of ``kinematics`` (imposed shear profile and
slab means of the same snapshot removed, ``slabs`` slabs across y; degrees of freedom
counted, so the estimate is unbiased for m <v'^2>):

    T_x = m <v'_x^2>,  T_y = m <v'_y^2>,  T_omega = I <(omega - <omega>)^2>,
    T = (T_x + T_y + T_omega) / 3      ((T_x + T_y) / 2 for shapes that do not rotate).

Note that this T is the paper's (the mean over the three degrees of freedom), not the
translational T = m <|v'|^2> / 2 of docs/conventions.md. Results also give the
anisotropy ratios T_x / T, T_y / T, T_omega / T (delta method).
"""

import attrs

from .base import TEMPERATURE, Observable
from .kinematics import temperatures, total_temperature


@attrs.define(eq=False, slots=False)
class GranularTemperature(Observable):
    """``slabs``: slabs across y for the local mean velocity; ``local_mean``: remove the
    slab means (else only the imposed profile)."""

    slabs: int = attrs.field(default=10, converter=int)
    local_mean: bool = True

    name = "temperature"
    needs = "snapshots"
    units = {"T_x": TEMPERATURE, "T_y": TEMPERATURE, "T_w": TEMPERATURE, "T": TEMPERATURE}

    def sample(self, state):
        super().sample(state)
        tx, ty, tw = temperatures(state, self.scene, self.slabs, self.local_mean)
        rot = type(self.scene.shape).rotating
        self._record(T_x=tx, T_y=ty, T_w=tw, T=total_temperature(tx, ty, tw, rot))

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        out = self._means(c)
        for k in ("T_x", "T_y", "T_w"):
            out[f"{k}_over_T"] = self._derived(lambda a, t: a / t, (k, "T"), c)
        return out
