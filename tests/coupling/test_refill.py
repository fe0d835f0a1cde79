"""Grains moving across the lattice: refill of uncovered nodes and the fluid's mass."""
import dataclasses

import numpy as np
import pytest

from simulator.coupling.exchange import MovingGrains, hydrodynamic_forces
from simulator.coupling.refill import move_grains
from simulator.lbm import fields
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.lattice import EX, EY
from simulator.lbm.solver import Fluid, FluidState, step


def drag_along(grains, fluid, state, pos, vel, n_steps, conserve_mass=True, record=None):
    """Prescribed motion: step the fluid, move the grains by vel, refill; record after each
    move (the force buffers still hold that step's exchange)."""
    base = fluid.boundaries[:-1]
    for _ in range(n_steps):
        state = step(fluid, state)
        pos = pos + vel
        grains, *_ = move_grains(grains, state.f, state.nx, pos, vel, np.zeros(len(pos)),
                                 conserve_mass=conserve_mass)
        fluid = dataclasses.replace(fluid, boundaries=base + (grains,))
        if record is not None:
            record(grains, state)
    return grains, fluid, state


def mean_fluid_density(grains, state):
    rho = state.interior().sum(axis=0)
    return rho[grains.mapping.fluid_mask()].mean()


def test_uncovered_nodes_get_the_equilibrium_of_their_neighbours_density_and_solid_velocity():
    ny, nx = 30, 30
    u = np.array([[0.03, 0.01]])
    grains = MovingGrains.build([[12.2, 14.7]], [6.0], ny, nx, vel_lu=u,
                                galilean_invariant=True, gap_lu=1.0)
    rng = np.random.default_rng(1)
    rho = 1 + 0.01 * rng.standard_normal((ny, nx))
    state = FluidState.at_equilibrium(rho, np.zeros((ny, nx)), np.zeros((ny, nx)))
    old_solid = ~grains.mapping.fluid_mask()
    f_before = state.interior().copy()
    moved, impulse, _, n_cov, n_unc = move_grains(grains, state.f, nx, [[13.4, 15.1]], u, [0.0],
                                                  conserve_mass=False)
    new_solid = ~moved.mapping.fluid_mask()
    uncovered = old_solid & ~new_solid
    assert n_unc == uncovered.sum() > 0 and n_cov == (new_solid & ~old_solid).sum() > 0
    for j, i in np.argwhere(uncovered):
        nb = [((j + dy), (i + dx) % nx) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
        nb = [(a, b) for a, b in nb if 0 <= a < ny and not old_solid[a, b]]
        rho_bar = np.mean([f_before[:, a, b].sum() for a, b in nb])
        expected = fields.equilibrium(rho_bar, u[0, 0], u[0, 1])[:, 0, 0]
        np.testing.assert_allclose(state.interior()[:, j, i], expected, rtol=1e-14)
    # Nodes that stay fluid are untouched without the mass correction.
    keep = ~old_solid & ~new_solid
    np.testing.assert_array_equal(state.interior()[:, keep], f_before[:, keep])
    # Covered nodes were at rest and the refill gives rho_bar u: the grain pays that momentum.
    assert impulse[0, 0] < 0 and impulse[0, 1] < 0


@pytest.mark.parametrize("conserve_mass", [True, False])
def test_disk_crossing_nodes_with_a_uniform_flow_feels_no_force_and_keeps_it_uniform(conserve_mass):
    """Covering and uncovering at the flow velocity: the refill is the flow's own equilibrium,
    so the fluid stays exactly uniform and Wen's exchange stays zero while the disk moves 6 nodes
    in x and 3 in y."""
    ny, nx = 32, 32
    u = np.array([[0.03, 0.015]])
    tau = 0.8
    grains = MovingGrains.build([[10.3, 12.6]], [6.0], ny, nx, vel_lu=u,
                                galilean_invariant=True, gap_lu=1.0)
    fluid = Fluid(Relaxation.mrt(tau), boundaries=make_boundaries() + (grains,))
    state = FluidState.at_equilibrium(np.ones((ny, nx)), np.full((ny, nx), u[0, 0]),
                                      np.full((ny, nx), u[0, 1]))
    stokes = Relaxation.mrt(tau).nu_lu * np.hypot(*u[0])
    forces = []
    grains, fluid, state = drag_along(grains, fluid, state, grains.pos_lu, u, 200, conserve_mass,
                                      record=lambda g, s: forces.append(hydrodynamic_forces(g)[0]))
    assert np.max(np.abs(forces)) <= 1e-6 * stokes
    fi = state.interior()
    mask = grains.mapping.fluid_mask()
    ux, uy = fields.velocity(fi)  # post-collision equals pre-collision for an equilibrium
    np.testing.assert_allclose(ux[mask], u[0, 0], atol=1e-12)
    np.testing.assert_allclose(uy[mask], u[0, 1], atol=1e-12)
    assert abs(mean_fluid_density(grains, state) - 1) < 1e-12


def channel(u=0.03, tau=0.8):
    ny, nx = 24, 48
    vel = np.array([[u, 0.0]])
    grains = MovingGrains.build([[10.2, 12.3]], [6.0], ny, nx, vel_lu=vel,
                                galilean_invariant=True, gap_lu=1.0)
    fluid = Fluid(Relaxation.mrt(tau), boundaries=make_boundaries("walls") + (grains,))
    state = FluidState.at_equilibrium(np.ones((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx)))
    return grains, fluid, state, vel


def test_disk_dragged_along_a_channel_causes_no_mass_drift():
    """The disk crosses the periodic channel (48 nodes) 1.25 times in 2000 steps, covering and
    uncovering ~1000 nodes; the fluid mass must stay M(0) + rho_0 (N(t) - N(0)), i.e. the mean
    density exactly 1 up to round-off (sums of ~1000 terms of order 1: < 1e-12)."""
    grains, fluid, state, vel = channel()
    means = []
    drag_along(grains, fluid, state, grains.pos_lu, vel, 2000,
               record=lambda g, s: means.append(mean_fluid_density(g, s)))
    assert np.max(np.abs(np.array(means) - 1)) < 1e-12


def test_plain_refill_drifts_which_is_why_the_defect_is_returned():
    """Without the correction, the same run loses mass steadily (measured -1.3e-6 per step in
    mean density at U = 0.03, tau = 0.8, links at the reference density): the test above would
    fail without the fix."""
    grains, fluid, state, vel = channel()
    means = []
    drag_along(grains, fluid, state, grains.pos_lu, vel, 2000, conserve_mass=False,
               record=lambda g, s: means.append(mean_fluid_density(g, s)))
    late = np.array(means[1000:]) - 1
    slope = np.polyfit(np.arange(late.size), late, 1)[0]
    assert -3e-6 < slope < -5e-7  # systematic (linear) and of the measured size


def test_free_disk_and_fluid_conserve_momentum_with_classical_exchange_and_impulses():
    """A free disk (rho_s/rho_f = 3, rotation held) thrown into fluid at rest in a periodic box.

    The fluid loses through the links exactly sum e_j (f_j + f_opp) (the classical exchange),
    the covered fluid's momentum and gains the refill's; the mass correction adds none. So
    fluid + grain momentum is conserved to round-off (sums of ~1000 terms: 1e-12 of P0)."""
    ny, nx = 32, 32
    r = 6.0
    vel = np.array([[0.02, 0.01]])
    mass = 3.0 * np.pi * r**2
    grains = MovingGrains.build([[10.3, 15.6]], [r], ny, nx, vel_lu=vel,
                                galilean_invariant=False, gap_lu=1.0)
    base = make_boundaries()
    fluid = Fluid(Relaxation.mrt(0.8), boundaries=base + (grains,))
    state = FluidState.at_equilibrium(np.ones((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx)))

    def momentum():
        fi = state.interior()
        mask = grains.mapping.fluid_mask()
        return np.array([np.tensordot(EX, fi, 1)[mask].sum(),
                         np.tensordot(EY, fi, 1)[mask].sum()]) + mass * vel[0]

    p0 = momentum()
    pos = grains.pos_lu
    for _ in range(600):  # the disk crosses ~5 nodes and loses ~70 % of its speed
        state = step(fluid, state)
        force = hydrodynamic_forces(grains)[0]
        pos = pos + vel
        grains, impulse, _, _, _ = move_grains(grains, state.f, nx, pos, vel, [0.0])
        vel = vel + (force + impulse) / mass
        grains = dataclasses.replace(grains, vel_lu=vel.copy())
        fluid = dataclasses.replace(fluid, boundaries=base + (grains,))
    assert np.hypot(*vel[0]) < 0.5 * np.hypot(0.02, 0.01)  # the fluid did brake the disk
    # Wen's rule instead (galilean_invariant=True) misses by 2.6e-4 of P0 here: this would fail.
    np.testing.assert_allclose(momentum(), p0, atol=1e-12 * np.hypot(*p0))
