"""``SlabObservable``: the base of observables built on velocity fluctuations.

Temperatures, velocity distributions, the kinetic stress and the profiles need the
peculiar velocity v' = w - c_b of ``kinematics``, whose default mean c_b (``mean="run"``,
the paper's) is the run's mean velocity profile: known only once the run is over. So
these observables record, per snapshot, the per-slab sums of powers of w and omega
(``kinematics.slab_sums``, computed once per snapshot for all of them by
``shared.Shared``; series ``slab_<key>``, samples x slabs) and form the
fluctuations when a result is asked for, with the means of the samples after the cut.

The steady-state cut of such an observable is the largest MSER cut of its own 1D series
and of T_x, T_y, T_omega about each snapshot's slab means (known sample by sample, so the
cut does not depend on the means it selects).
"""

from typing import ClassVar

import attrs

from .. import statistics
from .base import Observable
from .kinematics import check_mean, split_species_key, temperature_series
from .shared import ensure

PREFIX = "slab_"


@attrs.define(eq=False, slots=False)
class SlabObservable(Observable):
    """Base of the observables of velocity fluctuations, which record per-slab sums
    (``granflow.observables.kinematics``).

    Parameters
    ----------
    slabs : int
        Equal slabs across y for the local mean velocity. Default 10.
    mean : str
        Which mean the fluctuations are taken about: "run" (default, the paper's),
        "snapshot" or "imposed" (docs/conventions.md, "Fluctuations and
        temperatures").
    """

    slabs: int = attrs.field(default=10, converter=int)
    mean: str = attrs.field(default="run", converter=check_mean)

    powers: ClassVar[int] = 2   # highest power of w and omega whose sums are recorded

    def sample(self, state, shared=None):
        """Record the slab sums of ``state``; ``shared``: the snapshot's ``Shared``
        (made here if not given)."""
        super().sample(state)
        sums = ensure(shared, self.scene, state=state).slab_sums(self.slabs, self.powers)
        self._record(**{PREFIX + k: v for k, v in sums.items()})

    def unit(self, key):
        """Units of a key; the slab sums: n (count), wx<k>, wy<k> ((D / tau)^k), wxy
        (D^2 / tau^2), om<k> ((rad / tau)^k); a mixture's per species, s<j>_<key>, as
        <key>."""
        if not key.startswith(PREFIX):
            return super().unit(key)
        sub = split_species_key(key[len(PREFIX):])[1]  # a mixture's s<k>_<key>: <key>
        if sub == "n":
            return "1"
        if sub == "wxy":
            return "D^2 / tau^2"
        base = "rad / tau" if sub.startswith("om") else "D / tau"
        power = sub[2:]
        return base if power == "1" else f"({base})^{power}"

    def slab_series(self):
        """dict key -> (samples, slabs) array of the recorded slab sums."""
        return {k[len(PREFIX):]: v for k, v in self.series().items() if k.startswith(PREFIX)}

    def resolve_cut(self, cut="auto", keys=None):
        """``cut``, or the largest MSER cut of the 1D series and of the snapshot
        temperatures (module docstring)."""
        if not isinstance(cut, str):          # an integer: no series to look at
            return statistics.resolve_cut(cut)
        s = self.series()
        chosen = [s[k] for k in (keys if keys is not None else s) if s[k].ndim == 1]
        slab = self.slab_series()
        if slab:
            chosen.extend(temperature_series(slab, self.scene, "snapshot"))
        return statistics.resolve_cut(cut, *chosen)
