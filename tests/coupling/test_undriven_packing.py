"""A dense packing in fluid at rest, agitated once and then left alone, must calm down.

In the ``bench coupled`` scene (60 x 150, Phi = 0.8, d/dx = 8, a
one-node gap, tau = 0.52, r = 2.6) the grains' rms speed falls to ~0.0027 c_s by step 1000 and
then grows again, about x2 every 500 steps, with the fluid's density fluctuations (p99 of
|rho - 1|: 0.02 -> 0.10 by step 3000): energy out of nothing, hence a numerical instability of
the coupled scheme at low tau. The MRT rates s_e = s_eps = s_nu (1.92 here; the default of
:meth:`Relaxation.mrt`) leave the acoustic (bulk) modes almost undamped.

Measured with the same scene at tau = 0.505, 0.51 and 0.52 (the
viscosity scaled): s_e = s_eps = s_nu, 1.9 and 1.8 grow or are stopped by the density monitor
at every tau; 1.7 calms down at 0.52 only; 1.5 calms down at all three (rms Mach 0.0022 ->
0.0016, 0.0015 -> 0.0007, 0.0011 -> 0.0006). The shear cell therefore uses 1.5
(``resolution.bulk_rate``): with it all 77 cases of the default campaign run (two stopped
by the density guard at tau = 0.507 with s_nu), and the steady results do not move beyond
the run-to-run scatter (README). The cost: a free one-node shear layer at tau = 0.505 blows
up with 1.5 (tests/lbm/test_stability_window.py), so :meth:`Relaxation.mrt` keeps s_nu, and
the strict xfail below records that the defect is still there with it.

The suspect: the magic parameter Lambda = 3/16 sets the energy-flux rate
s_q = 1 / (1/2 + Lambda / (tau - 1/2)), which tends to 0 as tau -> 1/2 (0.026 at tau = 0.505,
0.10 at 0.52), so those moments are hardly relaxed. With s_e = s_eps = s_nu and Lambda = 0.001
(s_q = 1.43 at 0.505, 1.82 at 0.52) the packing calms down at all three tau, and the
stability window's shear layer survives at tau = 0.505 at Mach 0.03 and 0.1 (Lambda = 1/12 and
1/4 do not calm it; 0.01 only from tau = 0.51). But halfway walls are then no longer exact:
Poiseuille flow between them errs by 33 %, 6.6 %, 1.6 % and 0.4 % across 2, 4, 8 and 16 nodes
(any tau), and the pore throats of the shear cell are 1.3-3 nodes wide, so that is no free fix.
"""
from dataclasses import replace

import numpy as np
import pytest

from simulator import units
from simulator.bench import coupled as bench
from simulator.scenes.shear_cell.settings import Resolution
from simulator.coupling import step as coupled
from simulator.lbm.collision import Relaxation
from simulator.lbm.solver import Fluid


def rms_mach(c, s) -> float:
    p = s.dem.particles
    _, vel, _ = coupled.lattice_view(c.units, p)
    speed = np.hypot(vel[p.free, 0], vel[p.free, 1]) / units.CS_LU
    return float(np.sqrt(np.mean(speed ** 2)))


def nu_for_tau(tau: float) -> float:
    """The viscosity that puts the bench scene at lattice tau (its dt is fixed by its Mach)."""
    return bench.NU * (tau - 0.5) / (bench.lattice().tau - 0.5)


def calm_down(relaxation=None, nu_si=bench.NU):
    """(rms grain Mach at step 1000, at step 3000) of the undriven scene."""
    lat, fluid, c, s, _ = bench.build(60, 150, 0.8, nu_si=nu_si)
    if relaxation is not None:
        c = replace(c, fluid=Fluid(relaxation(lat.tau), fluid.boundaries, fluid.force_lu))
    s = coupled.advance(c, s, 1000, check_every=10 ** 9)
    early = rms_mach(c, s)
    s = coupled.advance(c, s, 2000, check_every=10 ** 9)
    return early, rms_mach(c, s)


@pytest.mark.parametrize("tau", [units.TAU_MIN, 0.51, 0.52])
def test_with_the_shear_cells_bulk_rate_the_undriven_packing_calms_down(tau):
    rate = Resolution().bulk_rate
    early, late = calm_down(lambda t: Relaxation.mrt(t, s_e=rate, s_eps=rate), nu_for_tau(tau))
    assert late < early  # measured 0.0022 -> 0.0016, 0.0015 -> 0.0007, 0.0011 -> 0.0006


@pytest.mark.xfail(strict=True, reason="coupled low-tau instability with s_e = s_eps = s_nu, "
                   "the default of Relaxation.mrt (module docstring): the agitation grows again "
                   "after ~1000 steps")
def test_with_s_e_equal_to_s_nu_the_undriven_packing_calms_down():
    early, late = calm_down()
    assert late < early  # measured 0.0027 -> 0.0126: grows


def test_with_an_energy_flux_rate_away_from_zero_the_undriven_packing_calms_down_at_tau_min():
    # The suspect of the module docstring: s_e = s_eps = s_nu, but s_q = 1.43 instead of 0.026.
    early, late = calm_down(lambda t: Relaxation.mrt(t, magic=1e-3), nu_for_tau(units.TAU_MIN))
    assert late < early  # measured 0.0015 -> 0.0007
