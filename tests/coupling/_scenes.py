"""Small coupled boxes shared by the coupling tests (lattice-unit friendly SI units)."""
import numpy as np

from simulator.coupling import step as cs
from simulator.dem import contacts as ct
from simulator.dem.particles import FREE, make_particles
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.solver import Fluid, FluidState
from simulator.units import LatticeUnits

#: dx = 0.1 mm, dt = 1 ms, rho_f = 1000: lattice velocity 1 = 0.1 m/s, lattice force 1 = 1e-5 N/m
UNITS = LatticeUnits(dx_si=1e-4, dt_si=1e-3, rho_si=1000.0)


def box(pos_lu, radius_lu, ratio, *, ny, nx, tau=0.8, vel_lu=None, y="periodic", kind=None,
        force_lu=None, kn_si=1e3, units=UNITS, **options):
    """(Coupling, CoupledState): grains at ``pos_lu`` with radii ``radius_lu`` (lattice units),
    rho_s/rho_f = ``ratio``, in fluid at rest; ``force_lu`` (N, 2) a constant force on each."""
    pos = np.asarray(pos_lu, float).reshape(-1, 2) * units.dx_si
    vel = None if vel_lu is None else np.asarray(vel_lu, float).reshape(-1, 2) * (
        units.dx_si / units.dt_si)
    p = make_particles(pos, np.asarray(radius_lu, float) * units.dx_si, ratio * units.rho_si,
                       kind=kind, vel=vel)
    law = ct.law_table(ct.PairLaw(kn_si=kn_si, restitution=0.5, mu_s=0.0))
    fluid = Fluid(Relaxation.mrt(tau), boundaries=make_boundaries(y))
    grain_force = None if force_lu is None else units.force_si(np.asarray(force_lu, float))
    options = {"gap_lu": 1.0, **options}  # one node unless a test asks for another gap
    return cs.build(fluid, FluidState.uniform(ny, nx), units, p, law,
                    grain_force_si=grain_force, **options)


def velocity_lu(c, s):
    return s.dem.particles.vel * c.units.dt_si / c.units.dx_si


__all__ = ["UNITS", "box", "velocity_lu", "FREE"]
