"""The bookkeeping of one executed collision, shared by the integrators' loops.

Plain ``numba.njit`` functions compiled into (and cached with) each generated loop.
"""

import numba as nb


@nb.njit(inline="always")
def kinetic_energy_lost(px, py, gx, gy, inv_m, inv_i, ta, tb):
    """-dE for impulse P on a (-P on b) of equal bodies: dE = P . g + 1/2 (2 |P|^2 / m +
    ((ca x P)^2 + (cb x P)^2) / I), g the pre-collision contact velocity, ta = ca x P,
    tb = cb x P (rules/base.py)."""
    return -(px * gx + py * gy + 0.5 * ((px * px + py * py) * 2.0 * inv_m
                                        + (ta * ta + tb * tb) * inv_i))


@nb.njit(inline="always")
def log_collision(k, t, i, j, px, py, rx, ry, cax, cay, elost, log_t, log_i, log_j,
                  log_p, log_r, log_c, log_e):
    """Write entry k of the collision log (fields as in ``CollisionLog``)."""
    log_t[k] = t
    log_i[k] = i
    log_j[k] = j
    log_p[k, 0] = px
    log_p[k, 1] = py
    log_r[k, 0] = rx
    log_r[k, 1] = ry
    log_c[k, 0] = cax
    log_c[k, 1] = cay
    log_e[k] = elost
