"""Velocity fluctuations of a snapshot: the shared definitions of the observables.

Peculiar velocity (used by temperatures, velocity distributions, kinetic stress and
profiles). The box height is cut into ``bins`` equal slabs in y. For body i in slab b,

    v'_i = v_i - u(y_i) - <v - u>_b ,    u(y) = (shear_rate (y - ly/2), 0),

where <.>_b is the mean over the bodies of slab b in the same snapshot (both
components). The imposed linear profile u is therefore removed exactly, whatever the
slab width, and any slab-wise deviation of the local mean velocity (an unsteady or
inhomogeneous flow) is removed too. ``local_mean=False`` subtracts u only.

Removing B slab means from N velocities leaves N - B degrees of freedom, so the sum of
squares underestimates N <v'^2> by the factor (N - B) / N (about 5 % for 216 bodies in
10 slabs). The estimators below divide by the degrees of freedom left (``dof``): for
fluctuations that are independent with a slab-wise constant mean, m sum v'^2 / (N - B)
is unbiased for m <v'^2>. The same holds for omega' = omega - <omega> (N - 1 dof).
"""

import numpy as np


def slab_index(y, ly, bins):
    """Slab (0 ... bins-1) of each height y, after wrapping y into [0, ly)."""
    y = np.mod(np.asarray(y, dtype=float), ly)
    return np.minimum((y * (bins / ly)).astype(np.int64), bins - 1)


def peculiar_velocities(state, boundary, bins=10, local_mean=True):
    """(v' of shape (n, 2), number of slab means removed) - see the module docstring."""
    box = state.box
    y = np.mod(state.positions[:, 1], box[1])
    v = np.array(state.velocities, dtype=float)
    v[:, 0] -= boundary.streaming_velocity(y, box)
    removed = 0
    if local_mean and bins > 0:
        b = slab_index(y, box[1], bins)
        counts = np.bincount(b, minlength=bins)
        occupied = counts > 0
        for c in (0, 1):
            sums = np.bincount(b, weights=v[:, c], minlength=bins)
            means = np.where(occupied, sums / np.maximum(counts, 1), 0.0)
            v[:, c] -= means[b]
        removed = int(occupied.sum())
    return v, removed


def angular_fluctuations(state):
    """omega - <omega> (the snapshot mean), one value per body."""
    w = np.asarray(state.angular_velocities, dtype=float)
    return w - w.mean()


def temperatures(state, scene, bins=10, local_mean=True):
    """(T_x, T_y, T_omega) of one snapshot: m sum v'_x^2 / dof, m sum v'_y^2 / dof,
    I sum omega'^2 / (N - 1); dof = N - (slab means removed)."""
    shape = scene.shape
    v, removed = peculiar_velocities(state, scene.boundary, bins, local_mean)
    n = len(v)
    dof = max(n - removed, 1)
    w = angular_fluctuations(state)
    tx = shape.mass * float(np.sum(v[:, 0] ** 2)) / dof
    ty = shape.mass * float(np.sum(v[:, 1] ** 2)) / dof
    tw = shape.moment_of_inertia * float(np.sum(w ** 2)) / max(n - 1, 1)
    return tx, ty, tw


def total_temperature(tx, ty, tw, rotating=True):
    """The paper's T = (T_x + T_y + T_omega) / 3; (T_x + T_y) / 2 for shapes that do not
    rotate (``Shape.rotating`` False: a smooth disk has no rotational degree of freedom)."""
    if rotating:
        return (tx + ty + tw) / 3.0
    return (tx + ty) / 2.0


def kinetic_stress(state, scene, bins=10, local_mean=True):
    """Kinetic pressure tensor (P_xx, P_xy, P_yy) of one snapshot, per unit area,
    positive in compression: (1/A) (N / dof) sum_i m v'_a v'_b (symmetric)."""
    v, removed = peculiar_velocities(state, scene.boundary, bins, local_mean)
    n = len(v)
    area = float(state.box[0] * state.box[1])
    f = scene.shape.mass * n / max(n - removed, 1) / area
    return (f * float(np.sum(v[:, 0] * v[:, 0])), f * float(np.sum(v[:, 0] * v[:, 1])),
            f * float(np.sum(v[:, 1] * v[:, 1])))


def area_fraction(scene, state):
    """N A_body / (lx ly)."""
    return state.n * scene.shape.area / float(state.box[0] * state.box[1])


def restitution(scene):
    """The normal coefficient of restitution of the scene's rule (``rule.e``), nan if
    the rule has none."""
    return float(getattr(scene.rule, "e", np.nan))
