"""``VelocityDistribution``: f(v'_x / sqrt(T_x)), f(v'_y / sqrt(T_y)), f(omega' / sqrt(T_omega)).

Per snapshot, with the peculiar velocities of ``kinematics`` (shear profile and slab
means removed; omega' = omega - <omega>), the central moments over the bodies

    m_k = (1/N) sum_i v'^k,   k = 2, 3, 4,

are recorded for each of the three components (keys ``m2_x``, ``m3_x``, ... with
``_x``, ``_y``, ``_w``), and a histogram of v' / sqrt(m_2) of that snapshot (unit
variance by construction; m_2 here is the plain mean square, which is m <v'^2> / m up to
the (N - B) / N of removing the slab means; the shape of the distribution is what is
compared with the standard normal). Results (delta method over the snapshot series):

    skewness = <m_3> / <m_2>^(3/2),   excess kurtosis = <m_4> / <m_2>^2 - 3,

both 0 for a Gaussian. For Gaussian fluctuations the deviations from a slab mean are
themselves Gaussian, so removing the means does not bias these ratios; for others the
excess kurtosis is pulled towards 0 by the factor (1 - 2 / n_b) (n_b bodies per slab,
about 22 for the paper's scene: a 9 % shrinkage of a non-zero kurtosis, none of a zero
one). ``local_mean=False`` avoids it where the mean flow is known to be the imposed one.
"""

import attrs
import numpy as np

from .base import Observable
from .histogram import Histogram, density
from .kinematics import angular_fluctuations, peculiar_velocities

COMPONENTS = ("x", "y", "w")


@attrs.define(eq=False, slots=False)
class VelocityDistribution(Observable):
    """``bins`` histogram bins over [-``extent``, ``extent``] (in units of the rms);
    ``slabs``/``local_mean`` as in ``GranularTemperature``."""

    bins: int = attrs.field(default=40, converter=int)
    extent: float = attrs.field(default=5.0, converter=float)
    slabs: int = attrs.field(default=10, converter=int)
    local_mean: bool = True

    name = "velocity_distribution"
    needs = "snapshots"

    @property
    def edges(self):
        return np.linspace(-self.extent, self.extent, self.bins + 1)

    def sample(self, state):
        super().sample(state)
        v, _ = peculiar_velocities(state, self.scene.boundary, self.slabs, self.local_mean)
        comps = {"x": v[:, 0], "y": v[:, 1], "w": angular_fluctuations(state)}
        for c, x in comps.items():
            m2 = float(np.mean(x ** 2))
            self._record(**{f"m2_{c}": m2, f"m3_{c}": float(np.mean(x ** 3)),
                            f"m4_{c}": float(np.mean(x ** 4))})
            scaled = x / np.sqrt(m2) if m2 > 0 else np.full_like(x, np.nan)
            self._record_histogram(f"f_{c}", density(scaled[np.isfinite(scaled)],
                                                     self.edges))

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        out = {}
        for k in COMPONENTS:
            m = (f"m2_{k}", f"m3_{k}", f"m4_{k}")
            out[f"skewness_{k}"] = self._derived(lambda a, b, _: b / a ** 1.5, m, c)
            out[f"kurtosis_{k}"] = self._derived(lambda a, _, d: d / a ** 2 - 3.0, m, c)
        return out

    def histograms(self, cut="auto"):
        c = self.resolve_cut(cut)
        return {f"f_{k}": Histogram.from_samples(self.edges, self._histograms[f"f_{k}"], c)
                for k in COMPONENTS}
