"""``OrientationalOrder``: the order tensor Q, S, theta_p and P(theta) (paper eq. 3.1).

With u_i = (cos angle_i, sin angle_i) the orientation of body i (for a dumbbell, the
line joining its disk centres),

    Q_ab = (1/N) < sum_i (2 u_a u_b - delta_ab) > ,

so Q_xx = -Q_yy = <cos 2 theta> and Q_xy = Q_yx = <sin 2 theta>, averaged over bodies
and snapshots. Q is symmetric and traceless; its eigenvalues are +-S with

    S = sqrt(Q_xx^2 + Q_xy^2)   (the order parameter, largest eigenvalue of <Q>),
    theta_p = atan2(Q_xy, Q_xx) / 2  in (-pi/2, pi/2]  (the angle of its eigenvector).

S and theta_p are computed from the time-averaged Q (as in the paper), with errors by
the delta method (``statistics.function_of_means``). The mean of the per-snapshot S,
``S_snapshot``, is also reported: it is biased upwards by finite N (an isotropic state
of N bodies has <S_snapshot> = sqrt(pi / (4 N)), while <S> -> 0).

P(theta): the density of theta mod pi in [-pi/2, pi/2), one histogram per snapshot.
Its two-term Fourier series is fixed by Q:
P(theta) ~ 1/pi + (2 S / pi) cos 2 (theta - theta_p)  (``fourier_fit``).

In a mixture (a ``Species`` shape) Q, S, theta_p and P(theta) are those of the bodies
of the oriented species (a disk's angle means nothing), and each oriented species k
also has its own: ``S[k]``, ``theta_p[k]``, ``Q_xx[k]``, ``Q_xy[k]`` (published) and
``S_snapshot[k]``.
"""

import math

import attrs
import numpy as np

from ..shapes.species import Species
from .base import ANGLE, Observable
from .histogram import Histogram, density, uniform_edges


@attrs.define(eq=False, slots=False)
class OrientationalOrder(Observable):
    """The orientational order: Q, S, theta_p and the distribution P(theta).

    Applies only to oriented bodies (``Shape.oriented``).

    Parameters
    ----------
    bins : int
        Histogram bins of P(theta) over a width pi. Default 36.
    """

    bins: int = attrs.field(default=36, converter=int)

    name = "order"
    needs = "snapshots"
    units = {"theta_p": ANGLE, "theta_p_snapshot": ANGLE}
    published = {"S": "orientational order parameter (largest eigenvalue of <Q>)",
                 "theta_p": "angle of the director (eigenvector of <Q>)",
                 "Q_xx": "order tensor <cos 2 theta>", "Q_xy": "order tensor <sin 2 theta>"}

    @property
    def edges(self):
        return uniform_edges(-0.5 * math.pi, 0.5 * math.pi, self.bins)

    def applies_to(self, scene):
        """Only bodies with an orientation (``Shape.oriented``)."""
        return scene.shape.oriented

    def species_results(self, scene):
        """S[k], theta_p[k], Q_xx[k], Q_xy[k] of each oriented species of a mixture."""
        extra = {}
        if not isinstance(scene.shape, Species):
            return extra
        for k, member in enumerate(scene.shape.members):
            if member.oriented:
                extra.update({f"S[{k}]": f"order parameter of species {k}",
                              f"theta_p[{k}]": f"director angle of species {k}",
                              f"Q_xx[{k}]": f"<cos 2 theta> of species {k}",
                              f"Q_xy[{k}]": f"<sin 2 theta> of species {k}"})
        return extra

    def start(self, scene, state):
        super().start(scene, state)
        self._groups = None
        shape = scene.shape
        if isinstance(shape, Species):
            # the oriented species: their indices, and the mask of their bodies
            kinds = [k for k, m in enumerate(shape.members) if m.oriented]
            species = np.asarray(state.species)
            self._groups = (kinds, np.isin(species, kinds), species)
            extra = self.species_results(scene)
            self.published = {**type(self).published, **extra}
            self.units = {**type(self).units,
                          **{key: ANGLE for key in extra if key.startswith("theta_p")},
                          **{f"theta_p_snapshot[{k}]": ANGLE for k in kinds}}

    def _order(self, th, suffix=""):
        """Record the snapshot's Q of the angles ``th`` under keys ending ``suffix``."""
        qxx = float(np.cos(2.0 * th).sum()) / len(th)
        qxy = float(np.sin(2.0 * th).sum()) / len(th)
        self._record(**{f"Q_xx{suffix}": qxx, f"Q_xy{suffix}": qxy,
                        f"S_snapshot{suffix}": math.hypot(qxx, qxy),
                        f"theta_p_snapshot{suffix}": 0.5 * math.atan2(qxy, qxx)})

    def sample(self, state):
        if self._groups is not None:
            Observable.sample(self, state)
            kinds, oriented, species = self._groups
            th = np.asarray(state.angles, dtype=float)
            self._order(th[oriented])
            for k in kinds:
                self._order(th[species == k], f"[{k}]")
            th = th[oriented]
            wrapped = np.mod(th + 0.5 * math.pi, math.pi) - 0.5 * math.pi
            self._record_histogram("P_theta", density(wrapped, self.edges))
            return
        super().sample(state)
        th = np.asarray(state.angles, dtype=float)
        qxx = float(np.cos(2.0 * th).sum()) / len(th)       # the means over bodies
        qxy = float(np.sin(2.0 * th).sum()) / len(th)
        self._record(Q_xx=qxx, Q_xy=qxy, S_snapshot=math.hypot(qxx, qxy),
                     theta_p_snapshot=0.5 * math.atan2(qxy, qxx))
        wrapped = np.mod(th + 0.5 * math.pi, math.pi) - 0.5 * math.pi
        self._record_histogram("P_theta", density(wrapped, self.edges))

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut, keys=("Q_xx", "Q_xy"))
        out = self._means(c, keys=("Q_xx", "Q_xy", "S_snapshot"))
        qxx = out["Q_xx"]
        out["Q_yy"] = attrs.evolve(qxx, value=-qxx.value)
        out["S"] = self._derived(lambda a, b: math.hypot(a, b), ("Q_xx", "Q_xy"), c)
        out["theta_p"] = self._derived(lambda a, b: 0.5 * math.atan2(b, a),
                                       ("Q_xx", "Q_xy"), c)
        for k in (self._groups[0] if self._groups is not None else ()):
            xx, xy = f"Q_xx[{k}]", f"Q_xy[{k}]"
            out.update(self._means(c, keys=(xx, xy, f"S_snapshot[{k}]")))
            out[f"S[{k}]"] = self._derived(lambda a, b: math.hypot(a, b), (xx, xy), c)
            out[f"theta_p[{k}]"] = self._derived(lambda a, b: 0.5 * math.atan2(b, a),
                                                 (xx, xy), c)
        return out

    def histograms(self, cut="auto"):
        c = self.resolve_cut(cut, keys=("Q_xx", "Q_xy"))
        return {"P_theta": Histogram.from_samples(self.edges, self._histograms["P_theta"],
                                                  c, ANGLE)}

    def fourier_fit(self, theta, cut="auto"):
        """1/pi + (2 S / pi) cos 2 (theta - theta_p), S and theta_p from ``result``."""
        r = self.result(cut)
        return (1.0 / math.pi + 2.0 * r["S"].value / math.pi
                * np.cos(2.0 * (np.asarray(theta) - r["theta_p"].value)))
