"""``VelocityDistribution``: f(v'_x / sqrt(T_x)), f(v'_y / sqrt(T_y)), f(omega' / sqrt(T_omega)).

With the peculiar velocities of ``kinematics`` (by default about the run's mean profile
and mean angular velocity), the central moments

    m_k = <sum_i v'^k> / <N>,   k = 2, 3, 4,

of each component (``x``, ``y``, and ``w`` for bodies that spin, ``Scene.spins``) give (delta method
over the per-snapshot sums)

    skewness = m_3 / m_2^(3/2),   excess kurtosis = m_4 / m_2^2 - 3,

both 0 for a Gaussian. The moments about the run's means come from the recorded sums of
w^k and omega^k (``SlabObservable``, powers 1 to 4) by the binomial expansion.

The histograms f are taken snapshot by snapshot, of v' / sqrt(m_2) of that snapshot
(unit variance by construction; the shape of the distribution is what is compared with
the standard normal). With ``mean="run"`` the mean removed is the run's mean profile
*up to that snapshot* (the final one is not known yet): after k snapshots it is off by
about sqrt(T / (k n_b)), n_b the bodies per slab, 1 / sqrt(k n_b) of the width of f.
With ``mean="snapshot"`` removing each snapshot's slab means pulls a non-zero excess
kurtosis towards 0 by the factor (1 - 2 / n_b).

In a mixture (a ``Species`` shape) each species has its own width (its temperature
over its mass): the histograms scale every body's v' by its own species' rms in the
snapshot (omega' over the bodies of species that spin only), so f is again of unit
variance; each species also has its moments, ``skewness_vx[k]``, ``kurtosis_vx[k]``,
... (published; ``_w[k]`` for species that spin), about its own means, and its second
moments as temperatures ``T_vx[k]`` = m_k m_2, ``T_vy[k]``, ``T_w[k]`` = I_k m_2 (not
published: ``Results.observables``).
"""

import attrs
import numpy as np

from ..statistics import function_of_means
from .fluctuating import PREFIX, SlabObservable
from .histogram import Histogram, density, uniform_edges
from ..shapes.species import Species
from .kinematics import PREFIXES, central_sums, species_part
from .shared import ensure

COMPONENTS = ("x", "y", "w")


@attrs.define(eq=False, slots=False)
class VelocityDistribution(SlabObservable):
    """Distributions of the scaled velocity fluctuations f_x, f_y, f_w; ``slabs`` and
    ``mean`` as for ``SlabObservable``.

    Parameters
    ----------
    bins : int
        Histogram bins. Default 40.
    extent : float
        The histograms cover [-extent, extent] in units of the rms. Default 5.
    """

    bins: int = attrs.field(default=40, converter=int)
    extent: float = attrs.field(default=5.0, converter=float)

    name = "velocity_distribution"
    published = {"skewness_vx": "skewness of v'_x", "skewness_vy": "skewness of v'_y",
                 "skewness_w": "skewness of omega'",
                 "kurtosis_vx": "excess kurtosis of v'_x",
                 "kurtosis_vy": "excess kurtosis of v'_y",
                 "kurtosis_w": "excess kurtosis of omega'"}
    needs = "snapshots"
    powers = 4

    @property
    def edges(self):
        return uniform_edges(-self.extent, self.extent, self.bins)

    @property
    def components(self):
        return self._components_of(self.scene.spinning)

    def species_results(self, scene):
        """A mixture's skewness and kurtosis of each component, per species."""
        extra = {}
        if isinstance(scene.shape, Species):
            for k, member_spins in enumerate(scene.spins):
                for c in self._components_of(member_spins):
                    name = "w" if c == "w" else "v" + c
                    extra[f"skewness_{name}[{k}]"] = f"skewness of {name} of species {k}"
                    extra[f"kurtosis_{name}[{k}]"] = (f"excess kurtosis of {name} of "
                                                      f"species {k}")
        return extra

    def start(self, scene, state):
        super().start(scene, state)
        self._running = None
        self._sampled = self.components   # the scene's, read once (not at every sample)
        self._mixture = None
        shape = scene.shape
        if isinstance(shape, Species):
            species = np.asarray(state.species)
            spins = np.array(scene.spins)
            self._mixture = (species, spins[species], shape.n_species)
            self.published = {**type(self).published, **self.species_results(scene)}
            self.units = {**type(self).units, **{
                f"T_{'w' if c == 'w' else 'v' + c}[{k}]": "m D^2 / tau^2"
                for k, member_spins in enumerate(scene.spins)
                for c in self._components_of(member_spins)}}

    @staticmethod
    def _components_of(spins):
        """The components of bodies that spin (``Scene.spins``) or do not."""
        return COMPONENTS if spins else COMPONENTS[:2]

    def _scaled(self, x):
        """x / rms, each body of a mixture by its own species' rms in this snapshot
        (omega' of the bodies of species that spin only)."""
        species, spinning, n_species = self._mixture
        out = []
        for row, values in enumerate(x):
            keep = spinning if row == 2 else np.ones(len(values), bool)
            ms = np.bincount(species[keep], weights=values[keep] ** 2,
                             minlength=n_species) / np.maximum(
                                 np.bincount(species[keep], minlength=n_species), 1)
            rms = np.sqrt(ms)
            rms[~(ms > 0)] = np.nan
            out.append(values[keep] / rms[species[keep]])
        return out

    def sample(self, state, shared=None):
        """Record the slab sums and, per component, the density of v' / sqrt(m_2) of
        this snapshot (module docstring)."""
        shared = ensure(shared, self.scene, state=state)
        super().sample(state, shared)
        w = shared.relative_velocities()
        comps = self._sampled
        x = np.array([w[:, 0], w[:, 1], state.angular_velocities][:len(comps)], dtype=float)
        slab_means, spin = self._centres(shared)
        x[:2] -= slab_means[:, shared.slab_index(self.slabs)]
        x[2:] -= spin
        if self._mixture is not None:
            for c, values in zip(comps, self._scaled(x)):
                self._record_histogram(f"f_{c}", density(values[None, :], self.edges)[0])
            return
        m2 = np.mean(x * x, axis=1)
        root = np.sqrt(m2)
        root[~(m2 > 0)] = np.nan      # no spread: no distribution
        for c, d in zip(comps, density(x / root[:, None], self.edges)):
            self._record_histogram(f"f_{c}", d)

    def _centres(self, shared):
        """The means removed in this snapshot: ((2, slabs) per-slab means of w_x, w_y,
        the mean of omega). Per slab: each snapshot's slab means, the running run means,
        or 0 for ``mean="imposed"``; omega: the snapshot's mean for ``mean="snapshot"``,
        else the running mean."""
        if self.mean == "snapshot":
            sums = shared.slab_sums(self.slabs, self.powers)
            omega = np.asarray(shared.state.angular_velocities, dtype=float)
            return (np.array([sums["wx1"], sums["wy1"]]) / np.maximum(sums["n"], 1.0),
                    omega.sum() / len(omega))
        running = self._running_sums()
        n = running["n"]
        spin = running["om1"].sum() / max(n.sum(), 1.0)
        if self.mean == "imposed":
            return np.zeros((2, self.slabs)), spin
        means = np.array([running["wx1"], running["wy1"]]) / np.maximum(n, 1.0)
        return np.where(n > 0, means, 0.0), spin

    def _running_sums(self):
        """Sums of n, w_x, w_y, omega per slab over the snapshots so far (kept as they
        come; rebuilt in the same order after ``restore``, so a continued run is bit
        for bit the same)."""
        keys = ("n", "wx1", "wy1", "om1")
        rows = {k: self._series[PREFIX + k] for k in keys}
        if self._running is None:
            self._running = {k: np.zeros(self.slabs) for k in keys}
            done = rows["n"]
        else:
            done = rows["n"][-1:]
        start = len(rows["n"]) - len(done)
        for i in range(start, len(rows["n"])):
            for k in keys:
                self._running[k] = self._running[k] + rows[k][i]
        return self._running

    def restore(self, scene, data):
        super().restore(scene, data)
        self._running = None
        return self

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        slab = self.slab_series()
        out = self._moments(slab, self.components, c)
        if self._mixture is not None:
            out.update(self._species_moments(slab, c))
        return out

    def _moments(self, slab, components, c, suffix="", scales=None):
        """skewness_<v>, kurtosis_<v> (names + ``suffix``) of ``components`` from the
        slab sums ``slab``; with ``scales`` (component -> mass or inertia) also the
        temperature T_<v> = scale m_2."""
        n = slab["n"].sum(axis=1)
        out = {}
        for k in components:
            m = [central_sums(slab, self.mean, c, PREFIXES[k], p).sum(axis=1)
                 for p in (2, 3, 4)]
            name = "w" if k == "w" else "v" + k
            out[f"skewness_{name}{suffix}"] = function_of_means(
                lambda a, b, _, cnt: (b / cnt) / (a / cnt) ** 1.5, [*m, n], c)
            out[f"kurtosis_{name}{suffix}"] = function_of_means(
                lambda a, _, d, cnt: (d / cnt) / (a / cnt) ** 2 - 3.0, [*m, n], c)
            if scales is not None:
                out[f"T_{name}{suffix}"] = function_of_means(
                    lambda a, cnt, s=scales[k]: s * a / cnt, [m[0], n], c)
        return out

    def _species_moments(self, slab, c):
        """Each species' skewness, kurtosis and temperature m_2 (times its mass or
        moment of inertia), about its own means."""
        out = {}
        scene = self.scene
        for k, (member, spins) in enumerate(zip(scene.shape.members, scene.spins)):
            scales = {"x": member.mass, "y": member.mass, "w": member.moment_of_inertia}
            out.update(self._moments(species_part(slab, k), self._components_of(spins),
                                     c, f"[{k}]", scales))
        return out

    def histograms(self, cut="auto"):
        c = self.resolve_cut(cut)
        return {f"f_{k}": Histogram.from_samples(self.edges, self._histograms[f"f_{k}"], c)
                for k in self.components}
