"""Moving solids and the stability window: a disk translating across the lattice sends density
pulses ~ its Mach number; past the solid Mach bound at small tau they blow up, and the monitor
stops the run with the step, the node and the quantity."""
import numpy as np
import pytest

from simulator import units
from simulator.coupling import step as coupled
from simulator.dem import contacts as ct
from simulator.dem.particles import BOTTOM, FREE, make_particles
from simulator.lbm import fields
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.monitor import InstabilityError
from simulator.lbm.solver import Fluid, FluidState

UNITS = units.LatticeUnits(dx_si=1e-3, dt_si=1e-3, rho_si=1000.0)  # 1 m/s is 1 lattice unit


def translating_disk(tau, mach, boundary="bounce_back"):
    """A disk of d/dx = 8 moving at a prescribed Mach number (glued kind: its velocity is held)
    in a periodic 64 x 128 box, beside a free disk at rest, both with the grain ``boundary``."""
    u = mach * units.CS_LU
    p = make_particles(np.array([[40e-3, 32e-3], [100e-3, 32e-3]]), np.array([4e-3, 4e-3]), 2500.0,
                       kind=np.array([BOTTOM, FREE]), vel=np.array([[u, 0.0], [0.0, 0.0]]))
    fluid = Fluid(Relaxation.mrt(tau), make_boundaries("periodic"))
    return coupled.build(fluid, FluidState.uniform(64, 128), UNITS, p, ct.law_table(ct.PairLaw(1e4)),
                         gap_lu=1.0, boundary=boundary)


def max_density_excursion(c, s, steps):
    worst = 0.0
    for _ in range(steps // 25):
        s = coupled.advance(c, s, 25)
        fi = fields.streamed(s.fluid.f, s.fluid.nx)
        rho = fields.density(fi)[s.grains.mapping.fluid_mask()]
        worst = max(worst, float(np.abs(rho - 1).max()))
    return worst


@pytest.mark.parametrize("boundary", ["bounce_back", "interpolated"])
def test_at_the_solid_mach_bound_pulses_stay_small(boundary):
    # Measured 0.019 (staircase) and 0.018 (interpolated) at tau = 0.51, Ma_solid = 0.05 (module
    # doc of simulator.units): 0.03 leaves room for noise yet fails if the pulses grew to the
    # 0.1 of the unstable case below.
    c, s = translating_disk(0.51, units.SOLID_MACH_MAX, boundary)
    assert max_density_excursion(c, s, 600) < 0.03


def test_the_interpolated_wall_moves_without_the_staircase_pulses():
    """At tau = 0.51 and Ma_solid = 0.1 the staircase's pulses blow up (next test); the
    interpolated wall moves through the link fractions instead of node by node, and its
    largest excursion was 0.046 over 1000 steps (module doc of simulator.units). 0.07 fails
    for a run that grows towards the guard's 0.1 and for the staircase's behaviour."""
    c, s = translating_disk(0.51, 0.1, "interpolated")
    assert max_density_excursion(c, s, 1000) < 0.07


def test_past_it_at_small_tau_the_monitor_stops_the_run():
    c, s = translating_disk(0.51, 0.1)
    with pytest.raises(InstabilityError, match=r"fluid instability at step \d+, node .* density deviation"):
        max_density_excursion(c, s, 1000)


def test_units_apply_the_solid_bound():
    kw = dict(d_si=2.5e-3, d_over_dx=8, nu_si=1e-4, rho_si=1000.0, u_max_si=0.01)
    lat = units.fluid_lattice(**kw, u_solid_max_si=0.05)
    assert lat.units.velocity_lu(0.05) / units.CS_LU == pytest.approx(units.SOLID_MACH_MAX)
    with pytest.raises(ValueError, match="u_solid_max_si"):
        units.fluid_lattice(**kw, u_solid_max_si=-1.0)
