"""The measured lower bound tau_min, and the run-time monitor that catches what gets past it.

Doubly periodic shear layer (Minion & Brown 1997) on 64^2 at Mach 0.1: two tanh layers of
sharpness kappa (kappa = 80 is under-resolved, about one node wide) with a small transverse
perturbation, run for ten turnover times n/U.
"""
import numpy as np
import pytest

from simulator import units
from simulator.lbm import fields
from simulator.lbm.collision import Relaxation
from simulator.lbm.monitor import InstabilityError
from simulator.lbm.solver import Fluid, FluidState, advance

N = 64
U = units.MACH_MAX * units.CS_LU


def shear_layer(kappa, u=U):
    y = (np.arange(N) + 0.5) / N
    X, Y = np.meshgrid(y, y)
    ux = np.where(Y <= 0.5, u * np.tanh(kappa * (Y - 0.25)), u * np.tanh(kappa * (0.75 - Y)))
    uy = u * 0.05 * np.sin(2 * np.pi * (X + 0.25))
    return FluidState.at_equilibrium(np.ones((N, N)), ux, uy)


def run(tau, kappa, bulk_rate=None, mach=units.MACH_MAX):
    u = mach * units.CS_LU
    relaxation = Relaxation.mrt(tau, s_e=bulk_rate, s_eps=bulk_rate)
    return advance(Fluid(relaxation), shear_layer(kappa, u), int(10 * N / u),
                   check_every=50, rho_dev_max=0.2, mach_max=0.5)


def test_tau_min_is_stable_on_the_sharpest_shear_layer():
    state = run(units.TAU_MIN, kappa=80)
    fi = fields.streamed(state.f, state.nx)
    assert np.isfinite(fi).all()
    assert np.abs(fields.density(fi) - 1).max() < 0.05


def test_below_tau_min_the_shear_layer_blows_up_and_the_monitor_says_where():
    # Measured: tau = 0.503 blows up at kappa >= 40 after ~1500-3600 steps; the monitor stops
    # it with the step, the node and the quantity instead of letting NaNs reach the output.
    with pytest.raises(InstabilityError, match=r"fluid instability at step \d+, node \(x=\d+, y=\d+\)"):
        run(0.503, kappa=80)


@pytest.mark.parametrize("tau, mach", [(0.52, units.MACH_MAX), (0.51, 0.03)])
def test_the_shear_cells_bulk_rate_keeps_the_sharpest_shear_layer_stable_down_to(tau, mach):
    # Measured: with s_e = s_eps = 1.5 (the shear cell's resolution.bulk_rate) the layer
    # stays within |rho - 1| < 0.002 here; at Mach 0.1 it blows up at tau = 0.51, at Mach 0.03
    # and 0.05 at tau = 0.505 (next test).
    state = run(tau, kappa=80, bulk_rate=1.5, mach=mach)
    fi = fields.streamed(state.f, state.nx)
    assert np.isfinite(fi).all()
    assert np.abs(fields.density(fi) - 1).max() < 0.05


def test_the_shear_cells_bulk_rate_breaks_the_sharpest_shear_layer_at_tau_min():
    # The known cost of s_e = s_eps = 1.5 (README, known defect): measured at Mach 0.03, the
    # campaign's bound, the monitor stops the layer after ~2800 steps; s_e = s_eps = 1.6, 1.7
    # and 1.8 blow up too, 1.9 and s_nu (1.98) do not. The shear cell's own cases at
    # tau = 0.5055 run with 1.5 (the stability study's water_tau_min), so this layer, one node
    # wide, is sharper than anything in the cell; this test flips if the scheme changes.
    with pytest.raises(InstabilityError, match="fluid instability at step"):
        run(units.TAU_MIN, kappa=80, bulk_rate=1.5, mach=0.03)


def test_monitor_reports_nan_density_and_mach():
    from simulator.lbm import monitor
    f = fields.padded(fields.equilibrium(np.ones((4, 5)), 0.0, 0.0))
    monitor.check(f, 5, 0, 0.1, 0.3)  # clean state passes
    bad = f.copy()
    bad[3, 2, 4] = np.nan
    with pytest.raises(InstabilityError, match=r"node \(x=3, y=1\): non-finite"):
        monitor.check(bad, 5, 7, 0.1, 0.3)
    bad[3, 2, 4] = f[3, 2, 4]
    bad[3, 2, 7] = np.nan  # padding column beyond the halo: never read, never reported
    monitor.check(bad, 5, 7, 0.1, 0.3)
    dense = fields.padded(fields.equilibrium(np.full((4, 5), 1.5), 0.0, 0.0))
    with pytest.raises(InstabilityError, match="density deviation"):
        monitor.check(dense, 5, 7, 0.1, 0.3)
    fast = fields.padded(fields.equilibrium(np.ones((4, 5)), 0.3, 0.0))
    with pytest.raises(InstabilityError, match="Mach number"):
        monitor.check(fast, 5, 7, 0.1, 0.3)
