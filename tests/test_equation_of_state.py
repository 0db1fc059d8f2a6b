"""Elastic hard disks at area fraction 0.2 against Henderson's equation of state, and the
collision-count / pressure consistency (requirement 3 d, e). See /work/shared/REFERENCES.md.

Z = 1 + (1 / (2 N T t)) sum_collisions r_ij . Delta p_i, T = kinetic energy / N (exact
and constant: elastic). The error bar is the standard error of the mean over B = 20
consecutive blocks, each long (>= 50 collisions per body) compared with the decay of
the pressure's time correlation (a few collision times), so blocks are independent.
Acceptance: |Z - Z_H| < 4 sigma + Henderson's accuracy (2e-4 Z up to 0.3) + the O(1/N)
finite-size difference between the NVE system and the thermodynamic limit, bounded by
(Z - 1) / N (N = 1024: 6e-4).
"""

import math

import numpy as np
import pytest

import granflow as gf

PHI = 0.2
Z_HENDERSON = (1.0 + PHI ** 2 / 8.0) / (1.0 - PHI) ** 2
G_HENDERSON = (1.0 - 7.0 * PHI / 16.0) / (1.0 - PHI) ** 2


def _blocks(shape, n, block_time, blocks=20, seed=5):
    scene = gf.Scene(shape, gf.NormalRestitution(1.0), gf.Periodic())
    sim = gf.Simulation(scene, gf.initial_state(scene, n, PHI, seed=seed))
    sim.advance(20.0, record=False)  # melt the lattice (~25 collisions per body)
    temp = sim.state.kinetic_energy(shape)[0] / n  # translational (molecular virial)
    z, omega = [], []
    for _ in range(blocks):
        log = sim.advance(block_time)
        virial = float(np.einsum("ij,ij->i", log.separation, log.impulse).sum())
        z.append(1.0 + virial / (2.0 * n * temp * block_time))
        omega.append(2.0 * len(log) / (n * block_time))  # per body, both partners count
    density = n / float(np.prod(sim.state.box))
    return np.array(z), np.array(omega), temp, density


def _mean_err(x):
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x)))


def test_disk_equation_of_state_henderson_and_enskog():
    n = 1024
    z, omega, temp, density = _blocks(gf.Disk(), n, block_time=75.0)
    zm, ze = _mean_err(z)
    assert ze < 2e-3  # the run is long enough for the comparison to mean something
    allowance = 4.0 * ze + 2e-4 * Z_HENDERSON + (Z_HENDERSON - 1.0) / n
    assert abs(zm - Z_HENDERSON) < allowance, (zm, ze, Z_HENDERSON)
    # virial / collision-rate consistency, Z - 1 = (sqrt(pi)/4) omega sigma sqrt(m/T):
    # exact in equilibrium for every density (no outside data); blockwise difference
    d = z - 1.0 - math.sqrt(math.pi) / 4.0 * omega / math.sqrt(temp)
    dm, de = _mean_err(d)
    assert abs(dm) < 4.0 * de, (dm, de)
    # Enskog collision frequency with Henderson's g(sigma)
    om, oe = _mean_err(omega)
    omega_e = 2.0 * math.sqrt(math.pi) * density * G_HENDERSON * math.sqrt(temp)
    assert abs(om - omega_e) < 4.0 * oe + omega_e * (2e-4 * Z_HENDERSON + 1.0 / n) / (
        Z_HENDERSON - 1.0)


@pytest.mark.slow
def test_short_dumbbells_behave_as_disks():
    """(e) aspect 1e-6: same Z and collision frequency as disks within statistics."""
    n = 256
    z, omega, temp, density = _blocks(gf.FusedDisks.dumbbell(1e-6), n, block_time=60.0)
    zm, ze = _mean_err(z)
    allowance = 4.0 * ze + 2e-4 * Z_HENDERSON + (Z_HENDERSON - 1.0) / n
    assert abs(zm - Z_HENDERSON) < allowance, (zm, ze, Z_HENDERSON)
    d = z - 1.0 - math.sqrt(math.pi) / 4.0 * omega / math.sqrt(temp)
    dm, de = _mean_err(d)
    assert abs(dm) < 4.0 * de, (dm, de)
