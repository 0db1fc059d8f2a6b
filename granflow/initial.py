"""``initial_state``: an overlap-free starting state at a given area fraction.

Method (fast and never hanging, up to lattice packing):

1. The box is square, side l = sqrt(n A / phi), A = the body's exact area.
2. Bodies aligned with x sit on a rectangular lattice of ncol x nrow >= n sites whose
   odd rows are shifted by o in x (o in {0, px/4, px/2}; this lets dumbbells nest). The
   first lattice (fewest columns first) whose bodies keep a positive gap to all
   neighbours is taken; n of its sites are chosen at random. If none fits, the area
   fraction is beyond what this construction reaches and ParameterError says so.
3. Rotating shapes are then melted: random velocities and spins, elastic event-driven
   dynamics in a periodic box for ``melt`` time units (default 2 D / sqrt(T) for rotating
   shapes, 0 for disks), which randomises orientations wherever there is room and can
   never create an overlap.
4. Velocities: Maxwellian at T = 1 (m <v'^2> / 2 = T per body), zero total peculiar
   momentum, plus the boundary's shear profile v_x = shear_rate (y - ly/2); angular
   velocities Maxwellian with I <omega^2> = T (zero for disks).

Mixtures (a ``Species`` shape): ``Species.counts(n)`` bodies of each species (the
number fractions rounded to whole bodies, deterministic); the box is sized from the sum
of the bodies' areas; the lattice is the one whose sites keep every pair of species
apart (each site could hold any species), and the species are dealt to the sites at
random. Each body's velocity is Maxwellian for its own mass (spin for its own moment
of inertia, species that spin only, ``Scene.spins``), scaled together so that the
mixture is at T = 1 with zero total momentum.
"""

import math

import numpy as np

from ._validate import finite, non_negative
from .boundaries import Periodic
from .contact import pair_functions
from .errors import ParameterError
from .integrators.event_driven import cell_geometry
from .rules import NormalRestitution
from .scene import Scene
from .shapes.species import Species, body_areas, body_inertias, body_masses, members
from .simulation import Simulation
from .state import State

MIN_GAP = 1e-6  # lattice bodies are at least this far apart (length)


def _lattice_gap(shape, px, py, offset):
    """Smallest gap between an aligned body and its lattice neighbours (both row parities),
    over all neighbours up to one row and column beyond contact range (in a mixture,
    over every pair of species)."""
    reach = 2.0 * shape.bounding_radius
    nr = int(math.ceil(reach / py)) + 1
    nc = int(math.ceil(reach / px)) + 1
    dr, dc, parity = np.meshgrid(np.arange(-nr, nr + 1), np.arange(-nc, nc + 1), [0, 1],
                                 indexing="ij")
    x = dc * px + offset * (((parity + dr) % 2) - parity)
    y = dr * py * np.ones_like(x)
    near = ~((dr == 0) & (dc == 0))  # every neighbour in the block, in reach or not
    kinds = members(shape)
    pairs = pair_functions(kinds[0])
    x, y = x[near].astype(float), y[near].astype(float)
    return min(float(pairs.gaps_to(a.params(), b.params(), x, y, 0.0,
                                   np.zeros(len(x))).min())
               for k, a in enumerate(kinds) for b in kinds[k:])


def _lattice(shape, n, side):
    """(px, py, offset, ncol, nrow) of the overlap-free lattice with the widest gap.

    Columns wider than the smallest disk and rows taller than half of it are tried.
    """
    dmin = min(float(np.min(s.disks()[1])) for s in members(shape))
    best = None
    for ncol in range(1, int(side / dmin) + 1):
        nrow = -(-n // ncol)
        nrow += nrow % 2
        px, py = side / ncol, side / nrow
        if py < 0.5 * dmin:
            continue
        for offset in (0.0, 0.25 * px, 0.5 * px):
            g = _lattice_gap(shape, px, py, offset)
            if g > MIN_GAP and (best is None or g > best[0]):
                best = (g, px, py, offset, ncol, nrow)
    return None if best is None else best[1:]


def _thermal_velocities(scene, state, rng, temperature=1.0):
    """Maxwellian velocities at T, zero peculiar momentum, plus the shear flow; Maxwellian
    spins for bodies with a rotational degree of freedom (``Scene.spins``), none for the
    others (smooth disks), whose spin no collision can change."""
    shape, boundary = scene.shape, scene.boundary
    n = state.n
    if isinstance(shape, Species):
        _thermal_mixture(scene, state, rng, temperature)
        return
    v = rng.normal(size=(n, 2))
    v -= v.mean(axis=0)
    v *= math.sqrt(2.0 * n * temperature / (shape.mass * np.sum(v ** 2)))
    v[:, 0] += boundary.streaming_velocity(state.positions[:, 1], state.box)
    state.velocities = v
    if scene.spinning:
        w = rng.normal(size=n)
        w *= math.sqrt(n * temperature / (shape.moment_of_inertia * np.sum(w ** 2)))
        state.angular_velocities = w
    else:
        state.angular_velocities = np.zeros(n)


def _thermal_mixture(scene, state, rng, temperature):
    """``_thermal_velocities`` for a mixture: v_i ~ N(0, T / m_i) per component, the
    mass-weighted mean removed (zero momentum), then scaled so that sum m v^2 = 2 n T;
    spins ~ N(0, T / I_i) for the bodies of species that spin (``Scene.spins``), scaled
    so that sum I w^2 = n_spinning T, 0 for the others."""
    shape, n = scene.shape, state.n
    m = body_masses(shape, state.species)
    v = rng.normal(size=(n, 2)) / np.sqrt(m)[:, None]
    v -= (m[:, None] * v).sum(axis=0) / m.sum()
    v *= math.sqrt(2.0 * n * temperature / float(np.sum(m[:, None] * v ** 2)))
    v[:, 0] += scene.boundary.streaming_velocity(state.positions[:, 1], state.box)
    state.velocities = v
    spinning = np.array(scene.spins)[state.species]
    w = np.zeros(n)
    if spinning.any():
        inertia = body_inertias(shape, state.species)[spinning]
        w[spinning] = rng.normal(size=int(spinning.sum())) / np.sqrt(inertia)
        w[spinning] *= math.sqrt(spinning.sum() * temperature
                                 / float(np.sum(inertia * w[spinning] ** 2)))
    state.angular_velocities = w


def initial_state(scene, n, area_fraction, seed=None, melt=None):
    """An overlap-free State of ``n`` bodies of ``scene.shape`` at ``area_fraction``.

    See the module docstring for the method.

    Parameters
    ----------
    scene : Scene
        Its shape and boundary (the shear profile of the velocities) are used.
    n : int
        Number of bodies, >= 2 (of a ``Species``: split by its number fractions,
        ``Species.counts``).
    area_fraction : float
        N A_body / box area (the sum of the bodies' areas over the box's), in (0, 1);
        the box is square.
    seed : int, optional
        Makes the state reproducible.
    melt : float, optional
        Time units of elastic dynamics that randomise the orientations (default
        2 D / sqrt(T) for rotating shapes, 0 for disks).

    Returns
    -------
    State
        Maxwellian velocities at T = 1 plus the boundary's shear profile.

    Raises
    ------
    granflow.ParameterError
        For bad arguments, a box the engines cannot run, or an area fraction beyond
        what the lattice construction reaches.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise ParameterError(f"n must be an integer >= 2, got {n!r}")
    phi = finite("area_fraction", area_fraction)
    if not 0.0 < phi < 1.0:
        raise ParameterError(f"area_fraction must be in (0, 1), got {area_fraction!r}")
    shape = scene.shape
    rotating = type(shape).rotating
    melt = (2.0 if rotating else 0.0) if melt is None else non_negative("melt", melt)
    mixed = isinstance(shape, Species)
    species = shape.species_of(int(n)) if mixed else np.zeros(int(n), np.int64)
    side = math.sqrt(float(np.sum(body_areas(shape, species))) / phi if mixed
                     else n * shape.area / phi)
    cell_geometry(shape, scene.boundary, (side, side))  # refuses a box the engines cannot run
    lattice = _lattice(shape, int(n), side)
    if lattice is None:
        reach = ("disks reach about 0.85 here" if not shape.oriented else
                 "aligned dumbbells with L/D = 1 reach about 0.75 here")
        raise ParameterError(
            f"cannot place {n} bodies at area fraction {phi:.4g}: no aligned lattice in "
            f"a square box fits them without overlap. Lower area_fraction ({reach}) or "
            "build the State yourself.")
    px, py, offset, ncol, nrow = lattice
    rng = np.random.default_rng(seed)
    sites = np.sort(rng.choice(ncol * nrow, size=n, replace=False))
    col, row = sites % ncol, sites // ncol
    pos = np.column_stack([(col + 0.5) * px + offset * (row % 2), (row + 0.5) * py])
    pos[:, 0] %= side
    if mixed:
        species = rng.permutation(species)
    state = State(pos, np.zeros((n, 2)), np.zeros(n), np.zeros(n), [side, side],
                  species=species)
    if rotating and melt > 0.0:
        melt_scene = Scene(shape, NormalRestitution(1.0), Periodic())
        _thermal_velocities(melt_scene, state, rng)
        sim = Simulation(melt_scene, state)
        sim.advance(melt, record=False)
        state = sim.state
        state.time = 0.0
        state.angles = np.mod(state.angles, 2.0 * math.pi)
    _thermal_velocities(scene, state, rng)
    return state
