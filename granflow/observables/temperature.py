"""``GranularTemperature``: T_x, T_y, T_omega and T (paper section 3.2).

With the peculiar velocities of ``kinematics`` (by default about the run's mean
velocity profile in ``slabs`` slabs and the run's mean angular velocity, as the paper
defines them; degrees of freedom counted, so the estimate is unbiased for m <v'^2>):

    T_x = m <v'_x^2>,  T_y = m <v'_y^2>,  T_omega = I <omega'^2>,
    T = (T_x + T_y + T_omega) / 3.

For bodies without a rotational degree of freedom (``Scene.spins`` False: smooth disks,
whose spin no collision changes) there is no rotational temperature: T = (T_x + T_y) / 2
and T_w is not reported; rough disks (a rotating disk under a rule that is not smooth)
have one. Results also
give the anisotropy ratios T_x / T, T_y / T (and T_omega / T) by the delta method.

In a mixture (a ``Species`` shape) it also publishes each species' temperatures,
``T[k]``, ``Tx[k]``, ``Ty[k]`` and (species that spin) ``Tw[k]``, k the species index
of ``State.species``, each species about its own mean velocities; T, Tx, Ty, Tw are
then the mixture's (``kinematics.species_temperatures``: T the fluctuation energy per
degree of freedom). In equilibrium (elastic, no shear) every species has the same T.
"""

import attrs

from ..statistics import function_of_means, mean_with_error
from .base import TEMPERATURE
from .fluctuating import SlabObservable
from ..shapes.species import Species
from .kinematics import species_temperatures, temperature_series, total_temperature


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

    def species_results(self, scene):
        """A mixture's T[k], Tx[k], Ty[k] and (species that spin) Tw[k]."""
        extra = {}
        if isinstance(scene.shape, Species):
            for k, spins in enumerate(scene.spins):
                extra[f"T[{k}]"] = f"granular temperature of species {k}"
                extra[f"Tx[{k}]"] = f"m <v'_x^2> of species {k}"
                extra[f"Ty[{k}]"] = f"m <v'_y^2> of species {k}"
                if spins:
                    extra[f"Tw[{k}]"] = f"I <omega'^2> of species {k}"
        return extra

    def start(self, scene, state):
        super().start(scene, state)
        if isinstance(scene.shape, Species):   # the species' results too (module docstring)
            extra = self.species_results(scene)
            self.published = {**type(self).published, **extra}
            self.units = {**type(self).units, **{key: TEMPERATURE for key in extra}}

    def derived_series(self, cut="auto"):
        """Tx, Ty, (Tw,) T per sample, about the means of the samples after ``cut``
        (and a mixture's per species)."""
        c = self.resolve_cut(cut)
        scene = self.scene
        if isinstance(scene.shape, Species):
            t = species_temperatures(self.slab_series(), scene, self.mean, c)
            if not scene.spinning:
                t.pop("Tw")
            return t
        tx, ty, tw = temperature_series(self.slab_series(), scene, self.mean, c)
        spins = scene.spinning
        return {"Tx": tx, "Ty": ty, **({"Tw": tw} if spins else {}),
                "T": total_temperature(tx, ty, tw, spins)}

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        s = self.derived_series(c)
        out = {k: mean_with_error(v, c) for k, v in s.items()}
        for k in ("Tx", "Ty", "Tw"):
            if k in s:
                out[f"{k}_over_T"] = function_of_means(lambda a, b: a / b, [s[k], s["T"]], c)
        return out
