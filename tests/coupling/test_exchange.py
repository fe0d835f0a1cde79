"""Moving-boundary bounce-back and momentum exchange on a disk (simulator.coupling.exchange)."""
import numpy as np
import pytest

from simulator.coupling import step as cs
from simulator.coupling.band import solid_lists
from simulator.coupling.exchange import (MovingGrains, fill_solid, fill_solid_equilibrium,
                                         hydrodynamic_forces, with_grains)
from simulator.lbm import fields
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.lattice import EX, EY, W
from simulator.lbm.solver import Fluid, FluidState, step
from ._scenes import box


def uniform_state(ny, nx, ux=0.0, uy=0.0):
    return FluidState.at_equilibrium(np.ones((ny, nx)), np.full((ny, nx), ux), np.full((ny, nx), uy))


def test_disk_at_rest_in_fluid_at_rest_feels_no_force_and_fluid_stays_at_rest():
    ny, nx = 30, 34
    grains = MovingGrains.build([[13.3, 15.8]], [6.5], ny, nx, galilean_invariant=True, gap_lu=1.0)
    fluid = Fluid(Relaxation.mrt(0.8), boundaries=make_boundaries() + (grains,))
    state = uniform_state(ny, nx)
    for _ in range(50):
        state = step(fluid, state)
        force, torque = hydrodynamic_forces(grains)
        # Round-off only: each of ~100 link terms is ~0.1 and exact at rest (f_opp = f_j).
        assert np.all(np.abs(force) < 1e-13) and abs(torque[0]) < 1e-13
    fi = state.interior()
    mask = grains.mapping.fluid_mask()
    assert np.abs(fi.sum(axis=0)[mask] - 1.0).max() < 1e-13


@pytest.mark.parametrize("u", [(0.05, 0.0), (0.04, -0.03)])
def test_disk_moving_with_a_uniform_flow_feels_no_force(u):
    """The bounced value equals the equilibrium the uniform flow already has, so the fluid stays
    uniform and the exchange of opposite links cancels in pairs. With the mapping held fixed the
    classical rule (without Wen et al.'s u_b terms) cancels too; Wen's correction matters once the
    grain crosses nodes (covering/uncovering), which this test does not exercise."""
    ny, nx = 32, 32
    tau = 0.9
    grains = MovingGrains.build([[15.6, 16.2]], [7.0], ny, nx, vel_lu=[u],
                                galilean_invariant=True, gap_lu=1.0)
    fluid = Fluid(Relaxation.mrt(tau), boundaries=make_boundaries() + (grains,))
    state = uniform_state(ny, nx, *u)
    nu = Relaxation.mrt(tau).nu_lu
    stokes = 1.0 * nu * np.hypot(*u)  # rho nu U, the force scale of a 2D Stokes drag
    for _ in range(100):
        state = step(fluid, state)
        force, torque = hydrodynamic_forces(grains)
        assert np.hypot(*force[0]) <= 1e-6 * stokes
        assert abs(torque[0]) <= 1e-6 * stokes * grains.mapping.r_h[0]
    fi = fields.streamed(state.f, state.nx)
    ux, uy = fields.velocity(fi)
    mask = grains.mapping.fluid_mask()
    np.testing.assert_allclose(ux[mask], u[0], atol=1e-12)
    np.testing.assert_allclose(uy[mask], u[1], atol=1e-12)


def test_disk_held_at_rest_in_a_uniform_flow_feels_a_force_along_the_flow():
    """The same set-up with the wrong grain velocity: the test above would see it."""
    ny, nx = 32, 32
    u = (0.04, -0.03)
    grains = MovingGrains.build([[15.6, 16.2]], [7.0], ny, nx, galilean_invariant=True, gap_lu=1.0)
    fluid = Fluid(Relaxation.mrt(0.9), boundaries=make_boundaries() + (grains,))
    state = uniform_state(ny, nx, *u)
    for _ in range(20):
        state = step(fluid, state)
    force = hydrodynamic_forces(grains)[0][0]
    stokes = Relaxation.mrt(0.9).nu_lu * np.hypot(*u)
    # Impulsively started flow past a disk: the force exceeds the steady Stokes scale.
    assert np.hypot(*force) > stokes
    assert force @ np.array(u) > 0.9 * np.hypot(*force) * np.hypot(*u)


def test_spinning_disk_feels_a_resisting_torque_and_no_net_force():
    ny, nx = 40, 40
    omega = 0.005
    grains = MovingGrains.build([[20.0, 20.0]], [8.0], ny, nx, omega_lu=[omega],
                                galilean_invariant=True, gap_lu=1.0)
    fluid = Fluid(Relaxation.mrt(1.0), boundaries=make_boundaries() + (grains,))
    state = uniform_state(ny, nx)
    for _ in range(200):
        state = step(fluid, state)
    force, torque = hydrodynamic_forces(grains)
    assert torque[0] * omega < 0
    # The disk is centred on a node corner, so the mapping is symmetric under 90 degree turns:
    # the net force vanishes to round-off relative to the torque / radius scale.
    assert np.hypot(*force[0]) < 1e-10 * abs(torque[0]) / 7.0


def test_grain_across_the_periodic_edge_sees_the_same_force_as_inside():
    """A link that crosses x = 0 writes into the halo column its fluid node pulls."""
    ny, nx = 28, 30
    drag = []
    for x0 in (15.3, 0.3):
        grains = MovingGrains.build([[x0, 14.1]], [6.0], ny, nx, vel_lu=[(0.02, 0.01)],
                                    galilean_invariant=True, gap_lu=1.0)
        fluid = Fluid(Relaxation.mrt(0.8), boundaries=make_boundaries() + (grains,))
        state = uniform_state(ny, nx)
        for _ in range(60):
            state = step(fluid, state)
        drag.append(hydrodynamic_forces(grains)[0][0])
    # Same problem shifted by 15 columns on a periodic lattice: equal up to round-off.
    np.testing.assert_allclose(drag[1], drag[0], rtol=1e-10)
    assert np.hypot(*drag[0]) > 0


def test_with_grains_puts_the_grains_last_and_replaces_old_ones():
    grains = MovingGrains.build([[10.0, 10.0]], [5.0], 20, 20, galilean_invariant=True, gap_lu=1.0)
    fluid = with_grains(Fluid(Relaxation.mrt(0.8)), grains)
    assert fluid.boundaries[-1] is grains and fluid.boundaries[:-1] == make_boundaries()
    other = MovingGrains.build([[11.0, 10.0]], [5.0], 20, 20, galilean_invariant=True, gap_lu=1.0)
    again = with_grains(fluid, other)
    assert again.boundaries[-1] is other and len(again.boundaries) == len(fluid.boundaries)


def test_the_solid_fill_from_the_owner_map_is_the_fill_over_each_grains_nodes():
    """fill_solid (one pass over the owner map) writes on every solid node exactly what
    fill_solid_equilibrium writes over the grains' node lists (the same expression per node:
    bitwise), and nothing on a fluid node; a moved grain's band mapping (no lists kept) and a
    grain across the periodic edge included. A node missed or a wrong grain's velocity fails."""
    c, s = box([[3.0, 12.3], [20.4, 11.8]], [5.2, 4.6], 2.0, ny=26, nx=30,
               vel_lu=[[0.01, -0.004], [-0.006, 0.002]])
    s.dem.particles.omega[:] = [0.3, -0.2]
    s = cs.advance(c, s, 30)  # the grains move: the mapping is now the band move's
    g = s.grains
    assert g.mapping.band is not None
    rng = np.random.default_rng(1)
    f0 = rng.random(s.fluid.f.shape)
    by_lists = f0.copy()
    fill_solid_equilibrium(by_lists, s.fluid.nx, g.pos_lu, g.vel_lu, g.omega_lu,
                           *solid_lists(g.mapping), g.rho_solid, EX, EY, W)
    s.fluid.f[...] = f0
    fill_solid(s.fluid, g)
    assert np.array_equal(s.fluid.f, by_lists)
    solid = g.mapping.owner[1:-1, 1:-1] >= 0
    assert solid.sum() > 50 and np.all(g.omega_lu != 0)
    nx = s.fluid.nx
    fi, f0i = s.fluid.f[:, 1:-1, 1:nx + 1], f0[:, 1:-1, 1:nx + 1]
    assert np.array_equal(fi[:, ~solid], f0i[:, ~solid])
    assert not np.any(fi[:, solid] == f0i[:, solid])
