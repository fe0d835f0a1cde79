"""Acceptance of issue 4 for the coupled step: mass of a disk crossing the lattice, settling
velocity converging with resolution, two disks slowed by the fluid before contact.

(Fluid + grain momentum in a periodic box with free grains: tests/coupling/test_step.py.)"""
import math

import numpy as np
import pytest

from simulator.coupling import step as cs
from simulator.dem import integrate
from simulator.dem.particles import BOTTOM, FREE
from simulator.units import LatticeUnits

from ._scenes import box, velocity_lu


def mass_excess(s):
    """Fluid mass minus rho_0 N_fluid minus the last step's link mass, which the next move
    returns (the moving-wall terms of the links add sum (f_opp - f_j) during a step; the
    defect correction of move_grains takes it back at the start of the next one)."""
    fi = s.fluid.interior()
    mask = s.grains.mapping.fluid_mask()
    return fi.sum(axis=0)[mask].sum() - mask.sum() - s.grains.mass_lu.sum()


@pytest.mark.parametrize("moving,boundary", [("prescribed", "bounce_back"),
                                             ("free", "bounce_back"),
                                             ("prescribed", "interpolated")])
def test_disk_translating_across_the_lattice_causes_no_mass_drift(moving, boundary):
    """A disk crossing a walled channel, at a prescribed velocity (a glued grain moving at
    constant speed) or free (thrown, braked by the fluid), covers and uncovers ~1000 nodes.
    The refill and the mass-defect correction keep the fluid mass at M(0) + rho_0 (N_fluid(t) -
    N_fluid(0)) plus the link mass in transit (~0.02 here, bounded), to round-off (sums of ~1000
    terms of order 1: 1e-11); the plain refill drifts by ~1e-6 per step in mean density
    (test_refill.py), i.e. 1e-3 per 1000 fluid nodes per step: this test would see it. The
    interpolated boundary does not conserve mass through its links even at rest; the same
    correction returns that too (its link mass is part of the defect)."""
    # The DEM needs one free grain to set its step: a second disk rests out of the way.
    kind = [BOTTOM if moving == "prescribed" else FREE, FREE]
    c, s = box([[10.2, 12.3], [36.0, 12.0]], [6.0, 5.0], 3.0, ny=24, nx=48, y="walls",
               kind=kind, vel_lu=[[0.03, 0.004], [0.0, 0.0]], boundary=boundary)
    dev = []
    s = cs.advance(c, s, 2000, on_step=lambda s: dev.append(mass_excess(s)))
    travelled = (s.dem.particles.pos[0, 0] / c.units.dx_si - 10.2) % 48
    assert travelled > 5
    assert np.max(np.abs(dev)) < 1e-11


def settling_velocity(n_per_d, tau=1.3):
    """Terminal velocity [m/s] of a disk (d = 1 mm, rho_s/rho_f = 2, nu = 1e-5 m2/s, reduced
    weight (rho_s - rho_f) pi R^2 g with g = 0.1 m/s2) settling in a box 4 d wide (periodic)
    and 10 d high (walls), at d/dx = ``n_per_d`` with tau fixed (dt ~ dx^2). Re ~ 0.06.
    Returns (mean velocity over the last quarter, its relative std, final height / d)."""
    d, nu, rho, g = 1e-3, 1e-5, 1000.0, 0.1
    dx = d / n_per_d
    units = LatticeUnits(dx_si=dx, dt_si=(tau - 0.5) * dx**2 / (3 * nu), rho_si=rho)
    nx, ny = 4 * n_per_d, 10 * n_per_d
    weight = -(2.0 - 1.0) * rho * math.pi * (d / 2) ** 2 * g
    c, s = box([[nx / 2, ny - 1.5 * n_per_d]], [n_per_d / 2], 2.0, ny=ny, nx=nx, tau=tau,
               y="walls", units=units, force_lu=[[0.0, units.force_lu(weight)]])
    n_steps = int(2.0 / units.dt_si)  # 2 s: 1.25 (4d)^2/nu, the width's viscous time
    v = []
    s = cs.advance(c, s, n_steps, on_step=lambda s: v.append(s.dem.particles.vel[0, 1]))
    v = np.array(v)
    late = v[3 * n_steps // 4:]
    return -late.mean(), late.std() / -late.mean(), s.dem.particles.pos[0, 1] / d


def test_settling_disk_reaches_a_terminal_velocity_that_converges_with_resolution():
    """d/dx = 8, 12, 16 at the same physics. Measured 6.49e-4, 5.82e-4, 5.54e-4 m/s: the
    differences shrink (6.7e-5 then 2.8e-5, order ~1.3: the gap r - r_h is one node, so the
    hydrodynamic radius converges like dx) and the velocity is steady over the last quarter
    of the run (std < 3 % of the mean: it still creeps up by ~2 %, the 2D flow across the
    periodic width developing on (4 d)^2 / nu; the disk is then > 6 d above the bottom wall)."""
    results = [settling_velocity(n) for n in (8, 12, 16)]
    u = [r[0] for r in results]
    for _, spread, height in results:
        assert spread < 0.03 and height > 6
    assert u[0] > u[1] > u[2] > 0
    assert abs(u[1] - u[0]) > 1.8 * abs(u[2] - u[1])
    assert abs(u[2] - u[1]) / u[2] < 0.07


def approach(wet: bool):
    """Two equal disks (R = 6, rho_s/rho_f = 3) 6 nodes apart thrown at each other at +-0.05
    (Mach 0.09); returns the relative approach speed (lattice units) in the step before the
    first contact force, or None if they never touch."""
    c, s = box([[18.0, 24.0], [36.0, 24.0]], [6.0, 6.0], 3.0, ny=48, nx=64, tau=0.8,
               vel_lu=[[0.05, 0.0], [-0.05, 0.0]])
    if not wet:  # the same DEM system without a fluid: DEM only
        dem = s.dem
        for _ in range(4000):
            v = velocity_lu(c, s)
            dem = integrate.advance(dem, c.n_sub)
            if np.abs(dem.particles.force).max() > 0:
                return v[0, 0] - v[1, 0]
        return None
    for _ in range(4000):
        v = velocity_lu(c, s)
        s = cs.step(c, s)
        if np.abs(s.dem.particles.force).max() > 0:
            return v[0, 0] - v[1, 0]
    return None


def test_two_disks_approaching_in_fluid_are_slowed_before_contact():
    """Dry, the disks meet at their initial relative speed 0.1. In the fluid they are braked
    by drag and by the film drained from the gap (one fluid node stays between touching
    disks): measured 0.0156 at contact, 6.4 times slower. Asserted: < half. (At +-0.02 they
    do not even touch: the film stops them 1.3 nodes apart.)"""
    dry = approach(wet=False)
    wet = approach(wet=True)
    assert dry == pytest.approx(0.1, rel=1e-9)
    assert wet is not None and 0 < wet < 0.5 * dry
