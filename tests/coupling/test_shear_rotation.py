"""A free disk at the centre of plane Couette flow turns at half the vorticity, -gamma_dot/2.

Stokes flow past a freely rotating cylinder in simple shear u = gamma_dot y: the torque-free
cylinder rotates with the fluid's local angular velocity, omega = -gamma_dot / 2, and on the
centre line it does not translate (for a circle exactly, whatever its radius, in
unbounded shear). The walls here are two diameters from the disk's surface: their effect on the
rotation enters at O((a/H)^2) ~ 1 % (H the gap, a the radius).
"""
import dataclasses

import numpy as np

from simulator.coupling import step as cs
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.solver import FluidState

from ._scenes import box

NY, NX, R, TAU = 60, 60, 6.0, 0.8
U_WALL = 0.01  # lattice units: gamma_dot = 2 U / NY, Re = gamma_dot R^2 / nu ~ 0.1


def spin(boundary: str, steps: int = 12000, every: int = 500, skip: int = 2000):
    """omega / (-gamma_dot / 2) of the disk every ``every`` lattice steps after the first
    ``skip`` (its spin-up), the fluid started on the linear profile. Placed 0.2 nodes above the
    centre line, the disk drifts along x at the fluid's speed there (~0.5 node per 1000 steps),
    so its staircase changes shape under it as the run goes on."""
    c, s = box([[NX / 2 + 0.3, NY / 2 + 0.2]], [R], 3.0, ny=NY, nx=NX, y="walls", tau=TAU,
               boundary=boundary)
    c = dataclasses.replace(c, fluid=dataclasses.replace(
        c.fluid, boundaries=make_boundaries("walls", -U_WALL, U_WALL)))
    y = np.arange(NY) + 0.5
    gamma_dot = 2 * U_WALL / NY
    ux = np.repeat((gamma_dot * (y - NY / 2))[:, None], NX, axis=1)
    s = dataclasses.replace(s, fluid=FluidState.at_equilibrium(np.ones((NY, NX)), ux, 0 * ux))
    s = cs.advance(c, s, skip)
    ratios = []
    for _ in range((steps - skip) // every):
        s = cs.advance(c, s, every)
        ratios.append(s.dem.particles.omega[0] * c.units.dt_si / (-gamma_dot / 2))
    return np.array(ratios)


def test_free_disk_in_couette_flow_turns_at_half_the_vorticity_wherever_it_sits():
    """Both boundaries turn the disk at -gamma_dot/2 on average; the staircase one swings with
    where the disk sits on the lattice (measured 0.991 ... 1.077 over the run), the
    interpolated one does not (0.984 ... 1.001). Bounds: the walls' ~1 % plus the interpolated
    boundary's ~1 % at r_h = 5 nodes (its drag error at this resolution, docs/records/
    square-array.md) for every sample; for the staircase only its mean, within 5 %, and a swing
    at least twice the interpolated one's (it is five times)."""
    staircase, interpolated = spin("bounce_back"), spin("interpolated")
    print(f"bounce_back: {staircase.min():.4f} ... {staircase.max():.4f}; "
          f"interpolated: {interpolated.min():.4f} ... {interpolated.max():.4f}")
    assert np.all(np.abs(interpolated - 1) < 0.025)
    assert abs(staircase.mean() - 1) < 0.05
    assert np.ptp(staircase) > 2 * np.ptp(interpolated)
