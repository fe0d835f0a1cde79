"""The shear cell's boundaries: the Couette drive of both phases and the drained floor.

Drive (``setup.drive``). The paper imposes the velocity gradient on the fluid at the domain
boundary and lets the fluid shear the grains through a frictionless top wall. The shear stress
the grains carry in steady flow, mu(I) sigma_s ~ 0.3 sigma_s = 6-36 Pa, can then only come from
the fluid's viscous stress eta_f gamma_dot (6e-3 Pa for water at 5.6 s-1, 0.7 Pa for 2500 eta_w
at 0.28 s-1), far too small: with that drive (``fluid_boundary``) the packing rides on the
bottom wall as a plug (tests/scenes/test_shear_cell.py shows it on a small cell). The default,
``rough_top``, is the closest drive that shears the grains: the top wall of the column is rough
(a layer of glued grains), permeable to the fluid, free to move vertically under sigma_s, and
translates at the velocity the fluid's Couette profile has at its height, so that grains and
fluid share the imposed gradient.

Frame. The velocity vanishes at mid-height of the granular column, y_ref = h/2: the fastest
solids (the glued layers of both walls) then move at gamma_dot h/2, the least possible. Moving
solids are held to a stricter Mach bound than the fluid (:data:`simulator.units.SOLID_MACH_MAX`),
so this frame, rather than the fluid's zero-mean frame, gives the largest time step.

Drainage (``setup.drain``). A sheared packing must dilate, and the fluid that fills its new pore
space flows in through the bed; until it has, the pore fluid is in suction and loads the
skeleton. With ``top`` (the paper's) the bottom layer is stuck to the box floor and the fluid
comes in through the top wall only; ``both`` (:class:`DrainedFloor`) stands the column on a clear
layer connected to the clear fluid above, which halves the drainage path (the tiny viscous cell
of tests/scenes/test_shear_cell.py rises twice as far in one strain) for ~20 % more nodes.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from simulator.coupling import step as coupled
from simulator.dem.particles import BOTTOM
from simulator.lbm.boundaries import make_boundaries


@dataclass(frozen=True)
class CouetteDrive:
    """Plane Couette u(y) = a gamma_dot (y - y_ref) on both phases, a = min(1, strain /
    ramp_strain): imposed on the bottom lattice wall (y = 0), the glued bottom grains
    (y = y_floor), the top of the fluid domain (y = H) and the rough top wall (y = y_wall)."""

    gamma_dot: float  # s-1
    height_si: float  # fluid domain height H [m]
    ramp_strain: float
    y_ref_si: float  # height where the velocity vanishes [m]
    y_floor_si: float  # base of the glued bottom layer [m] (> 0: clear fluid below it)

    def factor(self, strain: float) -> float:
        return 1.0 if self.ramp_strain <= 0 else min(1.0, strain / self.ramp_strain)

    def velocity(self, strain: float, y_si: float) -> float:
        """x-velocity of the imposed profile at height y [m s-1]."""
        return self.factor(strain) * self.gamma_dot * (y_si - self.y_ref_si)

    def apply(self, c: coupled.Coupling, s: coupled.CoupledState, strain: float) -> coupled.Coupling:
        """Set the wall and glued-grain velocities for the coming chunk; returns the coupling
        with the fluid boundaries at the new wall speeds."""
        p = s.dem.particles
        p.vel[p.kind == BOTTOM, 0] = self.velocity(strain, self.y_floor_si)
        s.dem.wall.set_velocity_x(self.velocity(strain, s.dem.wall.y))
        b = make_boundaries("walls", c.units.velocity_lu(self.velocity(strain, 0.0)),
                            c.units.velocity_lu(self.velocity(strain, self.height_si)))
        return replace(c, fluid=replace(c.fluid, boundaries=b))


def clear_fluid_from(s: coupled.CoupledState, d_mean: float) -> float:
    """Height above which the fluid is clear [m]: a diameter above the top wall, past the
    rough wall's hanging grains."""
    return float(s.dem.wall.y) + d_mean


@dataclass(frozen=True)
class DrainedFloor:
    """The clear fluid layer below the bottom grains connected to the clear fluid above the
    top wall (``drain: both``): after every sample, mass moves between the two so that both
    have their common mean density (and so pressure).

    Why: the box is closed, so a clear layer below the column has a fixed volume and cannot
    feed a dilating bed by itself (it sits at the bed's suction). Adding mass to it alone
    compresses the whole box instead (the fluid volume is fixed), so the mass is taken from the
    clear fluid above, as a pipe between the two would: the total is conserved. Each region's
    populations are scaled, which keeps every node's velocity; ``floor_inflow`` in the time
    series counts the mass moved to the lower layer."""

    n_rows: int  # interior rows 0 .. n_rows - 1 lie below the base of the bottom grain layer

    def refill(self, s: coupled.CoupledState, clear_from_si: float, dx_si: float) -> float:
        """Bring the layer below and the clear fluid above ``clear_from_si`` to their common
        mean density; returns the mass moved to the layer below (lattice units)."""
        f, nx = s.fluid.f, s.fluid.nx
        interior = f[:, 1:-1, 1:nx + 1]  # a view: scaling it scales the state
        clear = (np.arange(interior.shape[1]) + 0.5) * dx_si > clear_from_si  # row centres
        if not clear.any():
            return 0.0
        first = int(np.argmax(clear))  # the clear rows run to the top of the domain
        below, above = interior[:, :self.n_rows], interior[:, first:]
        m_below, m_above = float(below.sum()), float(above.sum())
        common = (m_below + m_above) / (below[0].size + above[0].size)
        interior[:, :self.n_rows] = below * (common * below[0].size / m_below)
        interior[:, first:] = above * (common * above[0].size / m_above)
        return common * below[0].size - m_below
