"""``GranularTemperature``: T_x, T_y, T_omega and T (paper section 3.2).

With the peculiar velocities of ``kinematics`` (by default about the run's mean
velocity profile in ``slabs`` slabs and the run's mean angular velocity, as the paper
defines them; degrees of freedom counted, so the estimate is unbiased for m <v'^2>):

    T_x = m <v'_x^2>,  T_y = m <v'_y^2>,  T_omega = I <omega'^2>,
    T = (T_x + T_y + T_omega) / 3.

For bodies that are not oriented (``Shape.oriented`` False: disks) there is no
rotational temperature: T = (T_x + T_y) / 2 and T_w is not reported. Results also
give the anisotropy ratios T_x / T, T_y / T (and T_omega / T) by the delta method.
"""

import attrs

from ..statistics import function_of_means, mean_with_error
from .base import TEMPERATURE
from .fluctuating import SlabObservable
from .kinematics import temperature_series, total_temperature


@attrs.define(eq=False, slots=False)
class GranularTemperature(SlabObservable):
    """The granular temperatures T_x, T_y, T_omega and T (m D^2 / tau^2).

    Parameters: ``slabs`` and ``mean``, as for ``SlabObservable``.
    """

    name = "temperature"
    needs = "snapshots"
    units = {"Tx": TEMPERATURE, "Ty": TEMPERATURE, "Tw": TEMPERATURE, "T": TEMPERATURE}
    published = {"T": "granular temperature (T_x + T_y + T_w) / 3 (disks: (T_x + T_y) / 2)",
                 "Tx": "m <v'_x^2>", "Ty": "m <v'_y^2>", "Tw": "I <omega'^2>",
                 "Tx_over_T": "T_x / T", "Ty_over_T": "T_y / T", "Tw_over_T": "T_w / T"}

    def derived_series(self, cut="auto"):
        """Tx, Ty, (Tw,) T per sample, about the means of the samples after ``cut``."""
        c = self.resolve_cut(cut)
        tx, ty, tw = temperature_series(self.slab_series(), self.scene.shape, self.mean, c)
        oriented = self.scene.shape.oriented
        return {"Tx": tx, "Ty": ty, **({"Tw": tw} if oriented else {}),
                "T": total_temperature(tx, ty, tw, oriented)}

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        s = self.derived_series(c)
        out = {k: mean_with_error(v, c) for k, v in s.items()}
        for k in s:
            if k != "T":
                out[f"{k}_over_T"] = function_of_means(lambda a, b: a / b, [s[k], s["T"]], c)
        return out
