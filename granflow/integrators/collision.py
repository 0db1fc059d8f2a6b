"""The execution of one predicted collision, shared by the integrators' loops.

Both loops (``event_loop.py``, ``retrospective_loop.py``) bring a pair to contact and
call ``execute_collision`` with the pair's separation and relative velocity; it finds
the contact (normal, arms) with the shape's ``contact`` kernel, the contact velocity
with the spins, the rule's impulse, the torques and the kinetic energy lost. The loop
then applies the changes of velocity and spin to its own arrays. The kernels are passed
in (the loop's specialised ``shape_contact`` and ``rule_impulse``), so this is one
function, inlined into every generated loop and cached with it.

Bodies are equal (mass m = 1 / inv_m, moment of inertia I = 1 / inv_i from the shape's
parameters ``sp[1]``, ``sp[2]``); the impulse P acts on body i, -P on body j.
"""

import collections

import numba as nb

# what ``execute_collision`` returns: approaching (False: a grazing contact, no
# impulse, every other field 0), the impulse on i (px, py), i's contact arm (cax, cay,
# from its centre of mass), the velocity change of i (dvx, dvy; j's is minus it), the
# spin changes of i and j (dwi, dwj) and the kinetic energy lost
Outcome = collections.namedtuple(
    "Outcome", "approaching px py cax cay dvx dvy dwi dwj energy_lost")


@nb.njit(inline="always")
def kinetic_energy_lost(px, py, gx, gy, inv_m, inv_i, ta, tb):
    """-dE for impulse P on a (-P on b) of equal bodies: dE = P . g + 1/2 (2 |P|^2 / m +
    ((ca x P)^2 + (cb x P)^2) / I), g the pre-collision contact velocity, ta = ca x P,
    tb = cb x P (rules/base.py)."""
    return -(px * gx + py * gy + 0.5 * ((px * px + py * py) * 2.0 * inv_m
                                        + (ta * ta + tb * tb) * inv_i))


@nb.njit(inline="always")
def execute_collision(shape_contact, rule_impulse, rotating, dissipative, sp, rp, rx, ry,
                      gx, gy, thi, wi, thj, wj, since_i, since_j):
    """The outcome of the collision of bodies i and j at contact.

    r = (rx, ry): centre of i minus centre of j (through the partner's image); g = (gx,
    gy): v_i - v_j (minus the image's velocity); angles thi, thj, spins wi, wj;
    since_i, since_j: time since each body's last collision (for rules that use it).
    The contact velocity is g + w_i x ca - w_j x cb (ca, cb the arms from the shape's
    contact kernel); a contact with g_contact . n >= 0 is not approaching and exchanges
    no impulse. Otherwise P = rule impulse, dv_i = P / m, dw_i = (ca x P) / I,
    dw_j = -(cb x P) / I and, with ``dissipative``, the energy lost
    (``kinetic_energy_lost``; 0 otherwise).
    """
    nx, ny, cax, cay, cbx, cby = shape_contact(sp, sp, rx, ry, gx, gy, thi, wi, thj, wj)
    if rotating:
        gx += -wi * cay + wj * cby
        gy += wi * cax - wj * cbx
    if gx * nx + gy * ny >= 0.0:
        return Outcome(False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    inv_m = 1.0 / sp[1]
    inv_i = 1.0 / sp[2]
    px, py = rule_impulse(rp, inv_m, inv_m, inv_i, inv_i, nx, ny, cax, cay, cbx, cby, gx,
                          gy, since_i, since_j)
    ta = cax * py - cay * px
    tb = cbx * py - cby * px
    elost = 0.0
    if dissipative:
        elost = kinetic_energy_lost(px, py, gx, gy, inv_m, inv_i, ta, tb)
    return Outcome(True, px, py, cax, cay, px * inv_m, py * inv_m, ta * inv_i,
                   -(tb * inv_i), elost)


@nb.njit(inline="always")
def log_collision(log, k, t, i, j, hit, rx, ry):
    """Write entry k of the collision log arrays ``log`` (``loop_state.LogArrays``,
    fields as in ``CollisionLog``): time t, bodies i and j, the impulse and contact arm
    of the outcome ``hit`` and the separation (rx, ry)."""
    log.time[k] = t
    log.i[k] = i
    log.j[k] = j
    log.impulse[k, 0] = hit.px
    log.impulse[k, 1] = hit.py
    log.separation[k, 0] = rx
    log.separation[k, 1] = ry
    log.contact[k, 0] = hit.cax
    log.contact[k, 1] = hit.cay
    log.energy_lost[k] = hit.energy_lost
