"""The coupled step: sub-cycling from the stability bounds, fluid + grain momentum, units."""
import math

import numpy as np
import pytest

from simulator.coupling import step as cs
from simulator.dem import integrate

from ._scenes import UNITS, box, velocity_lu


def test_subcycle_ratio_comes_from_the_contact_duration_and_the_verlet_bound():
    c, s = box([[16.3, 16.1]], [6.0], 3.0, ny=32, nx=32)
    p, law = s.dem.particles, s.dem.law
    dt_dem = min(integrate.DEFAULT_DT_FRACTION * integrate.contact_time(p, law),
                 integrate.stable_dt(p, law))
    assert c.n_sub == math.ceil(UNITS.dt_si / dt_dem) > 1
    assert s.dem.dt_si * c.n_sub == pytest.approx(UNITS.dt_si, rel=1e-12)
    assert s.dem.dt_si <= dt_dem
    # t_c ~ kn^-1/2: a 16x stiffer contact needs ~4x the sub-steps
    c4, _ = box([[16.3, 16.1]], [6.0], 3.0, ny=32, nx=32, kn_si=16e3)
    assert 3.5 < c4.n_sub / c.n_sub < 4.5


def test_unit_helpers_are_consistent_with_units_py():
    # a grain of lattice mass m under lattice force F accelerates at F/m in lattice units
    m_si = 3.0 * 1000.0 * math.pi * (6e-4) ** 2
    assert cs.mass_lu(UNITS, m_si) == pytest.approx(3.0 * math.pi * 36.0, rel=1e-12)
    assert cs.torque_si(UNITS, 2.0) == pytest.approx(UNITS.force_si(2.0) * UNITS.dx_si)


@pytest.mark.parametrize("average,boundary", [(True, "bounce_back"), (False, "bounce_back"),
                                              (True, "interpolated")])
def test_free_grains_and_fluid_conserve_momentum_through_collisions(average, boundary):
    """Three free grains (rho_s/rho_f = 3) thrown at each other in a periodic box at rest: they
    collide (DEM sub-steps, one fluid node kept between them) and are braked by the fluid.
    Classical exchange + covering impulses is exactly what the fluid loses, pair forces cancel
    pair by pair, and the force still in transit is counted (see momentum_lu): the total must
    hold to round-off, ~1e-13 of P0 after sums of ~1e4 terms of order 1. The interpolated
    boundary writes other values into the links, but the classical exchange is still what the
    fluid loses through them (simulator.coupling.owner_scan._bounce): the same bound holds."""
    c, s = box([[13.3, 24.2], [24.2, 24.9], [19.4, 12.0]], [5.0, 5.5, 5.0], 3.0, ny=48, nx=48,
               vel_lu=[[0.04, 0.0], [-0.03, 0.0], [0.0, 0.03]], average=average,
               boundary=boundary)
    p0 = cs.momentum_lu(c, s)
    contacts = []
    s = cs.advance(c, s, 600, on_step=lambda s: contacts.append(
        np.abs(s.dem.particles.force).max()))
    assert max(contacts) > 0  # they did touch
    assert np.all(np.hypot(*velocity_lu(c, s).T) < 0.02)  # and the fluid braked them
    np.testing.assert_allclose(cs.momentum_lu(c, s), p0, atol=1e-12 * np.hypot(*p0))


def test_a_grain_never_produces_non_finite_output_when_it_diverges():
    """A diverging grain is stopped by the every-step grain check with the fix named, before
    the DEM sees a non-finite position (light disk, one-step force, low viscosity: the
    period-2 mode of test_light grows from round-off)."""
    c, s = box([[16.0, 16.0]], [4.0], 0.5, ny=32, nx=32, tau=0.51, force_lu=[[1e-4, 0.0]],
               average=False)
    with pytest.raises((cs.GrainInstabilityError, RuntimeError)) as err:
        cs.advance(c, s, 2000)
    assert "average" in str(err.value) or "Mach" in str(err.value)


def test_grain_moving_with_a_uniform_flow_keeps_its_velocity_on_average():
    """A free disk co-moving with a uniform flow (U = (0.03, 0.015), 400 steps, ~14 nodes).
    The classical exchange vanishes in a uniform flow (links come in opposite pairs along each
    lattice line), but the covering/uncovering impulses, rho U (N_cov - N_unc), are given per
    step: measured up to 27x the Stokes scale rho nu |U| in a single step, 0.4 % of it on
    average (they telescope), and the disk's velocity stays within 0.75 % of U. So the
    issue's "<= 1e-6 of the Stokes scale" holds for Wen's exchange alone (test_exchange.py),
    not for the momentum-conserving choice of the coupled step, whose per-step force is noisy
    and whose mean is right. Bounds: mean force < 1 %, velocity < 1.5 % of U."""
    import dataclasses

    from simulator.lbm.solver import FluidState

    u = np.array([0.03, 0.015])
    c, s = box([[10.3, 12.6]], [7.0], 3.0, ny=32, nx=32, vel_lu=[u], tau=0.8)
    s = dataclasses.replace(s, fluid=FluidState.at_equilibrium(
        np.ones((32, 32)), np.full((32, 32), u[0]), np.full((32, 32), u[1])))
    forces, vels = [], []
    s = cs.advance(c, s, 400, on_step=lambda s: (forces.append(s.force_lu[0, :2].copy()),
                                                 vels.append(velocity_lu(c, s)[0].copy())))
    stokes = c.fluid.relaxation.nu_lu * np.hypot(*u)
    assert np.hypot(*np.mean(forces, axis=0)) < 0.01 * stokes
    assert np.abs(np.array(vels) - u).max() < 0.015 * np.hypot(*u)


def test_a_position_made_non_finite_stops_the_step_as_a_guard_error():
    """A grain whose DEM sub-steps left its position non-finite is stopped before its move
    reaches the lattice, by the error the run-time guards raise (a failed case with a message,
    not a crash in the owner map's indexing)."""
    c, s = box([[12.0, 12.0]], [5.0], 2.0, ny=24, nx=24)
    s = cs.advance(c, s, 2)
    s.dem.particles.pos[0, 0] = np.inf
    with pytest.raises(cs.GrainInstabilityError, match="lattice step 2"):
        cs.step(c, s)
    assert issubclass(cs.GrainInstabilityError, cs.GUARD_ERRORS)


@pytest.mark.parametrize("threshold", [0.3, 0.05])
def test_the_grain_guard_finds_the_first_grain_at_or_above_its_speed_bound(threshold):
    """The every-step grain check against the speed |U| dt / dx / c_s of each grain, computed
    the plain way: the first grain at or above the bound (NaN included) is the one found, with
    its speed; a speed a millionth below the bound passes."""
    dt, dx = 1.7e-4, 3.1e-4
    unit = math.sqrt(cs.CS2) * dx / dt  # m/s per unit of the lattice speed over c_s
    angles = np.linspace(0.1, 6.0, 7)
    speeds = threshold * np.array([0.2, 0.999999, 0.5, 1.5, 2.0, 0.1, 3.0])
    vel = (speeds * unit)[:, None] * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    g, speed = cs._first_fast(vel, dt, dx, threshold)
    assert g == 3
    assert speed == pytest.approx(math.hypot(*(vel[3] * dt / dx)) / math.sqrt(cs.CS2), rel=1e-15)
    assert cs._first_fast(vel[:3], dt, dx, threshold) == (-1, 0.0)
    vel[1, 1] = np.nan
    assert cs._first_fast(vel, dt, dx, threshold)[0] == 1
    vel[1] = [np.inf, 0.0]
    assert cs._first_fast(vel, dt, dx, threshold)[0] == 1
