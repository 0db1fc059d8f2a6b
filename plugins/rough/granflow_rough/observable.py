"""``SpinTemperature``: translational and rotational temperatures of bodies that spin.

granflow's ``GranularTemperature`` gives T_omega about the run's mean spin and the
mean velocity profile in slabs (for rough disks too: ``Scene.spins``). This observable
reports the quantities of cooling theory, about each snapshot's means, per snapshot and
for any shape (units m D^2 / tau^2),

    T_tr  = m <|v - u(y)|^2> / 2     (per translational degree of freedom; u the
                                      boundary's streaming profile, the mean removed)
    T_rot = I <(omega - <omega>)^2>  (per rotational degree of freedom)
    R     = T_rot / T_tr             (1 at equipartition)

with the means over the bodies of each snapshot (N / (N - 1) corrects the bias of the
mean removed), and as results the means of the series with blocking errors and the
ratio of the means by the delta method (``granflow.statistics``).
"""

import attrs
import numpy as np

import granflow
from granflow.observables import Observable
from granflow.observables.base import DIMENSIONLESS, TEMPERATURE
from granflow.observables.kinematics import relative_velocities
from granflow.statistics import function_of_means

__all__ = ["SpinTemperature", "temperatures"]


def temperatures(state, shape, boundary=None):
    """(T_tr, T_rot) of one state: per degree of freedom, about the snapshot's mean
    velocity (relative to ``boundary``'s streaming profile if given) and mean spin
    (m D^2 / tau^2)."""
    w = (np.array(state.velocities, dtype=float) if boundary is None
         else relative_velocities(state, boundary))
    n = len(w)
    w = w - w.mean(axis=0)
    om = np.asarray(state.angular_velocities, dtype=float)
    om = om - om.mean()
    t_tr = shape.mass * float(np.sum(w * w)) / (2.0 * (n - 1))
    t_rot = shape.moment_of_inertia * float(np.sum(om * om)) / (n - 1)
    return t_tr, t_rot


@granflow.register
@attrs.define(eq=False, slots=False)
class SpinTemperature(Observable):
    """T_tr, T_rot and R = T_rot / T_tr per snapshot (module docstring)."""

    name = "spin_temperature"
    needs = "snapshots"
    units = {"T_tr": TEMPERATURE, "T_rot": TEMPERATURE, "R": DIMENSIONLESS,
             "R_of_means": DIMENSIONLESS}
    published = {"T_rot": "rotational temperature I <omega'^2>",
                 "R_of_means": "<T_rot> / <T_tr>"}

    def sample(self, state):
        super().sample(state)
        t_tr, t_rot = temperatures(state, self.scene.shape, self.scene.boundary)
        self._record(T_tr=t_tr, T_rot=t_rot, R=t_rot / t_tr)

    def result(self, cut="auto"):
        self._check_samples()
        out = self._means(cut)
        s = self.series()
        out["R_of_means"] = function_of_means(lambda a, b: a / b, [s["T_rot"], s["T_tr"]],
                                              self.resolve_cut(cut))
        return out
