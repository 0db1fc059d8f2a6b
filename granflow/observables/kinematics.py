"""Velocity fluctuations: the shared definitions of the observables.

The paper (section 3.2) defines the fluctuating velocities v'_x = v_x - <v_x>,
v'_y = v_y, omega' = omega - <omega>, with <v_x> the local mean velocity, averaged over
all its realisations in each of 10 bins across the channel, and <omega> the mean
angular velocity, constant across the box. granflow cuts the box height into ``slabs``
equal slabs in y and writes w = v - u(y) for the velocity relative to the imposed
profile u(y) = (shear_rate (y - ly/2), 0). The peculiar velocity of body i in slab b is

    v'_i = w_i - c_b,

where the mean ``c_b`` removed is chosen by ``mean``:

* ``"run"`` (default, the paper's): c_b = <w>_b, the mean of w over every body found in
  slab b in every snapshot of the measurement (after the steady-state cut), so the
  run's mean velocity profile (linear within a slab, plus the slab's mean deviation
  from the imposed profile, close to 0 under homogeneous shear). omega' = omega -
  <omega> with the run's mean angular velocity.
* ``"snapshot"``: c_b the mean of w over the bodies in slab b in the same snapshot, and
  omega about the snapshot's mean. This also removes collective fluctuations of whole
  slabs: at area fraction 0.7, L/D 1, e 0.7, N 216 it gives T_x about 13 % below the
  paper's definition (docs/conventions.md).
* ``"imposed"``: c_b = 0, the imposed profile only (the frame of the exact energy
  balance of ``EnergyBalance``); omega as for ``"run"``.

Observables record, per snapshot and slab, the sums of powers of w and omega
(``slab_sums``); ``fluctuation_sums`` turns them into sums of powers of v' and omega'
once the run's means are known. Removing each snapshot's slab means leaves n_b - 1
degrees of freedom in slab b (``dof``), and the estimators divide by them, so that
m sum v'^2 / dof is unbiased for m <v'^2>; the run's means are estimated from about
(samples x N) values, so their bias, of relative size slabs / (N x effective samples),
is left out (dof = n_b).

Mixtures (a ``Species`` shape): the sums are also recorded per species, under the keys
``s<k>_<key>`` (``species_slab_sums``), and each species' fluctuations are taken about
that species' own means (the same three choices of ``mean``). Species k has
T_x[k] = m_k <v'_x^2>_k, ... (``species_temperatures``); the mixture's T_x, T_y are
their averages weighted by each species' degrees of freedom (the mean of m v'^2 over
all bodies), T_omega that over the species whose bodies spin (``Scene.spins``: oriented
bodies, or any rotating body under a rule that is not smooth), and T the kinetic energy
of the fluctuations per degree of freedom, (n (T_x + T_y) + n_o T_omega) / (2 n + n_o),
n_o the bodies that spin (the paper's (T_x + T_y + T_omega) / 3 when all do). The
kinetic stress sums m_k over the species.
"""

import math

import numpy as np

from ..shapes.species import Species, body_areas

MEANS = ("run", "snapshot", "imposed")
PREFIXES = {"x": "wx", "y": "wy", "w": "om"}   # component -> prefix of its slab sums


def check_mean(mean):
    """``mean`` if it is one of ``MEANS``, else ValueError naming them."""
    if mean not in MEANS:
        raise ValueError(f"mean must be one of {', '.join(MEANS)}, got {mean!r}")
    return mean


def slab_index(y, ly, bins):
    """Slab (0 ... bins-1) of each height y, after wrapping y into [0, ly)."""
    y = np.mod(np.asarray(y, dtype=float), ly)
    return np.minimum((y * (bins / ly)).astype(np.int64), bins - 1)


def relative_velocities(state, boundary):
    """w = v - u(y) (n, 2): velocities relative to the imposed shear profile."""
    box = state.box
    y = np.mod(state.positions[:, 1], box[1])
    w = np.array(state.velocities, dtype=float)
    w[:, 0] -= boundary.streaming_velocity(y, box)
    return w


def slab_sums(w, omega, b, slabs, powers=2):
    """Per-slab sums of one snapshot: dict key -> array (slabs,).

    ``w`` (n, 2): velocities relative to the imposed profile (``relative_velocities``);
    ``omega`` (n,): angular velocities; ``b`` (n,): slab of each body (``slab_index``).
    Keys: ``n`` (bodies), ``wxy`` (sum of w_x w_y), ``wx1`` ... ``wxP``, ``wy1`` ...
    ``wyP`` and ``om1`` ... ``omP`` (sums of w_x^k, w_y^k, omega^k, k = 1 ... ``powers``),
    in this order. All in one ``np.bincount`` (each sum over the bodies in their order,
    as one ``np.bincount`` per key would add them; x^k is computed as x^(k-1) x).
    """
    terms = np.empty((2 + 3 * powers, len(b)))              # one row per key
    terms[0] = 1.0
    terms[1] = w[:, 0] * w[:, 1]
    xk = terms[2:].reshape(3, powers, -1)                   # [component, k - 1, body]
    xk[:, 0] = w[:, 0], w[:, 1], omega
    for k in range(1, powers):
        np.multiply(xk[:, k - 1], xk[:, 0], out=xk[:, k])
    rows = np.arange(0, len(terms) * slabs, slabs)[:, None]  # row r: bins r*slabs ...
    sums = np.bincount((b + rows).ravel(), weights=terms.ravel(), minlength=rows.size * slabs)
    keys = ["n", "wxy"] + [f"{p}{k}" for p in PREFIXES.values() for k in range(1, powers + 1)]
    return dict(zip(keys, sums.reshape(len(terms), slabs)))


def species_key(k, key):
    """The key of species k's slab sum ``key``: ``s<k>_<key>``."""
    return f"s{k}_{key}"


def split_species_key(key):
    """(k, base key) of a species' key ``s<k>_<key>``, (None, key) for the others."""
    head, sep, rest = key.partition("_")
    if sep and len(head) > 1 and head[0] == "s" and head[1:].isdigit():
        return int(head[1:]), rest
    return None, key


def species_part(series, k):
    """Species k's sums of a series dict (keys ``s<k>_...``) under their base keys."""
    head = f"s{k}_"
    return {key[len(head):]: v for key, v in series.items() if key.startswith(head)}


def species_slab_sums(w, omega, b, slabs, powers, species, n_species):
    """``slab_sums`` of the bodies of each species, keys ``s<k>_<key>``."""
    out = {}
    for k in range(n_species):
        mask = species == k
        for key, v in slab_sums(w[mask], omega[mask], b[mask], slabs, powers).items():
            out[species_key(k, key)] = v
    return out


def _centres(series, mean, cut, prefix):
    """The mean c removed from the quantity ``prefix`` (wx, wy or om): an array that
    broadcasts against the (samples, slabs) sums."""
    n, s1 = series["n"], series[f"{prefix}1"]
    if mean == "snapshot":
        if prefix == "om":   # about each snapshot's mean over all bodies
            return (s1.sum(axis=1) / np.maximum(n.sum(axis=1), 1.0))[:, None]
        return s1 / np.maximum(n, 1.0)
    if prefix != "om" and mean == "imposed":
        return np.zeros(n.shape[1])
    tail = slice(min(cut, len(n)), None)
    if prefix == "om":       # the run's mean angular velocity, one value for the box
        total = n[tail].sum()
        return np.full(n.shape[1], s1[tail].sum() / total if total else 0.0)
    counts = n[tail].sum(axis=0)
    return np.where(counts > 0, s1[tail].sum(axis=0) / np.maximum(counts, 1.0), 0.0)


def central_sums(series, mean, cut, prefix, power):
    """sum over each slab of (x - c)^power, x the quantity ``prefix`` (samples, slabs),
    from the recorded sums of its powers (binomial expansion)."""
    c = _centres(series, mean, cut, prefix)
    total = np.zeros_like(series["n"])
    for k in range(power + 1):
        sk = series["n"] if k == 0 else series[f"{prefix}{k}"]
        total = total + math.comb(power, k) * (-c) ** (power - k) * sk
    return total


def fluctuation_sums(series, mean, cut=0):
    """dict of (samples, slabs) arrays from ``slab_sums`` series: ``xx``, ``yy``, ``xy``
    (sums of v'_x^2, v'_y^2, v'_x v'_y), ``ww`` (sum of omega'^2), ``dof`` (translational
    degrees of freedom left in each slab) and ``n`` (bodies)."""
    check_mean(mean)
    n = series["n"]
    cx, cy = _centres(series, mean, cut, "wx"), _centres(series, mean, cut, "wy")
    xy = series["wxy"] - cy * series["wx1"] - cx * series["wy1"] + cx * cy * n
    dof = np.maximum(n - 1.0, 0.0) if mean == "snapshot" else n
    return {"xx": central_sums(series, mean, cut, "wx", 2),
            "yy": central_sums(series, mean, cut, "wy", 2), "xy": xy,
            "ww": central_sums(series, mean, cut, "om", 2), "dof": dof, "n": n}


def _temperature_parts(series, shape, mean, cut):
    """(T_x, T_y, T_omega, dof, dof_omega) per sample of the bodies whose sums
    ``series`` holds, all of ``shape`` (a plain shape)."""
    f = fluctuation_sums(series, mean, cut)
    n = f["n"].sum(axis=1)
    dof = np.maximum(f["dof"].sum(axis=1), 1.0)
    dof_w = np.maximum(n - 1.0, 1.0) if mean == "snapshot" else np.maximum(n, 1.0)
    return (shape.mass * f["xx"].sum(axis=1) / dof, shape.mass * f["yy"].sum(axis=1) / dof,
            shape.moment_of_inertia * f["ww"].sum(axis=1) / dof_w, dof, dof_w)


def species_temperatures(series, scene, mean, cut=0):
    """A mixture's temperatures per sample (module docstring): dict with, for each
    species k, ``Tx[k]``, ``Ty[k]``, ``Tw[k]`` (species that spin only,
    ``Scene.spins``) and ``T[k]``, and the mixture's ``Tx``, ``Ty``, ``Tw`` and ``T``."""
    out = {}
    parts = []
    for k, (member, spins) in enumerate(zip(scene.shape.members, scene.spins)):
        tx, ty, tw, dof, dof_w = _temperature_parts(species_part(series, k), member, mean,
                                                    cut)
        parts.append((tx, ty, tw, dof, dof_w, spins))
        out[f"Tx[{k}]"], out[f"Ty[{k}]"] = tx, ty
        if spins:
            out[f"Tw[{k}]"] = tw
        out[f"T[{k}]"] = total_temperature(tx, ty, tw, spins)
    dof = sum(p[3] for p in parts)
    out["Tx"] = sum(p[0] * p[3] for p in parts) / dof
    out["Ty"] = sum(p[1] * p[3] for p in parts) / dof
    rot = [p for p in parts if p[5]] or parts
    out["Tw"] = sum(p[2] * p[4] for p in rot) / sum(p[4] for p in rot)
    n_o = sum(p[4] for p in parts if p[5])
    out["T"] = (dof * (out["Tx"] + out["Ty"]) + n_o * out["Tw"]) / (2.0 * dof + n_o)
    return out


def temperature_series(series, scene, mean, cut=0):
    """(T_x, T_y, T_omega) per sample (1D arrays) of ``scene``'s bodies: m sum v'_x^2 /
    dof, m sum v'_y^2 / dof, I sum omega'^2 / dof_omega (dof_omega = N - 1 about each
    snapshot's mean, else N); a mixture's (``species_temperatures``)."""
    shape = scene.shape
    if isinstance(shape, Species):
        t = species_temperatures(series, scene, mean, cut)
        return t["Tx"], t["Ty"], t["Tw"]
    f = fluctuation_sums(series, mean, cut)
    n = f["n"].sum(axis=1)
    dof = np.maximum(f["dof"].sum(axis=1), 1.0)
    dof_w = np.maximum(n - 1.0, 1.0) if mean == "snapshot" else np.maximum(n, 1.0)
    return (shape.mass * f["xx"].sum(axis=1) / dof, shape.mass * f["yy"].sum(axis=1) / dof,
            shape.moment_of_inertia * f["ww"].sum(axis=1) / dof_w)


def kinetic_stress_series(series, shape, area, mean, cut=0):
    """Kinetic pressure tensor (P_xx, P_xy, P_yy) per sample, per unit area, positive in
    compression: (1/A) (N / dof) sum_i m v'_a v'_b (symmetric); a mixture's sums that
    over its species."""
    if isinstance(shape, Species):
        parts = [kinetic_stress_series(species_part(series, k), member, area, mean, cut)
                 for k, member in enumerate(shape.members)]
        return tuple(sum(p[c] for p in parts) for c in range(3))
    f = fluctuation_sums(series, mean, cut)
    n = f["n"].sum(axis=1)
    k = shape.mass * n / (np.maximum(f["dof"].sum(axis=1), 1.0) * area)
    return (k * f["xx"].sum(axis=1), k * f["xy"].sum(axis=1), k * f["yy"].sum(axis=1))


def temperatures(state, scene, bins=10, mean="snapshot"):
    """(T_x, T_y, T_omega) of one snapshot alone (``mean`` "snapshot" or "imposed": a
    single snapshot has no run mean; "run" is taken as "imposed")."""
    mean = "imposed" if check_mean(mean) == "run" else mean
    w = relative_velocities(state, scene.boundary)
    omega = np.asarray(state.angular_velocities, dtype=float)
    b = slab_index(state.positions[:, 1], state.box[1], bins)
    sums = slab_sums(w, omega, b, bins)
    if isinstance(scene.shape, Species):
        sums.update(species_slab_sums(w, omega, b, bins, 2, state.species,
                                      scene.shape.n_species))
    sums = {k: v[None, :] for k, v in sums.items()}
    tx, ty, tw = temperature_series(sums, scene, mean)
    return float(tx[0]), float(ty[0]), float(tw[0])


def scene_total_temperature(series, scene, mean, cut=0):
    """T per sample of ``scene``'s bodies: ``total_temperature`` of
    ``temperature_series``, or a mixture's (``species_temperatures``)."""
    if isinstance(scene.shape, Species):
        return species_temperatures(series, scene, mean, cut)["T"]
    return total_temperature(*temperature_series(series, scene, mean, cut),
                             scene.spinning)


def total_temperature(tx, ty, tw, spins=True):
    """The paper's T = (T_x + T_y + T_omega) / 3; (T_x + T_y) / 2 for bodies without a
    rotational degree of freedom (``Scene.spins`` False: a smooth disk, whose spin no
    collision changes)."""
    if spins:
        return (tx + ty + tw) / 3.0
    return (tx + ty) / 2.0


def area_fraction(scene, state):
    """N A_body / (lx ly) (a mixture: the sum of the bodies' areas over lx ly)."""
    if isinstance(scene.shape, Species):
        return float(np.sum(body_areas(scene.shape, state.species))) / float(
            state.box[0] * state.box[1])
    return state.n * scene.shape.area / float(state.box[0] * state.box[1])


def restitution(scene):
    """The normal coefficient of restitution of the scene's rule: ``rule.e``, or that
    of the rule it wraps (a TC model's ``rule.rule.e``: e of every collision it does
    not make elastic); nan if there is none."""
    rule = scene.rule
    while not hasattr(rule, "e") and hasattr(rule, "rule"):
        rule = rule.rule
    return float(getattr(rule, "e", np.nan))
