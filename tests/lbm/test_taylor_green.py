"""Taylor-Green vortex: kinetic energy decays as exp(-4 nu k^2 t).

The vortex and the fit of its decay rate are those of the convergence study
(:func:`simulator.studies.fluid_convergence.taylor_green`), here at the fixed u0 = 0.01 of the
fluid-solver acceptance."""
import pytest

from simulator.studies.fluid_convergence import taylor_green

N = 64


@pytest.mark.parametrize("tau", [0.51, 0.8, 1.5])
def test_energy_decay_rate_within_one_percent(tau):
    # Measured: 0.05 % (tau 0.51), 0.007 % (0.8), 0.6 % (1.5); the error grows with nu k^2 per step.
    assert taylor_green(N, tau, u0=0.01) < 0.01
