"""Body-force-driven Poiseuille flow between resting halfway walls (Guo forcing)."""
import pytest

from simulator.lbm.collision import Relaxation
from simulator.studies.fluid_convergence import poiseuille_errors

NY = 16


def poiseuille(rel, u_max):
    return poiseuille_errors(NY, rel, u_max)


@pytest.mark.parametrize("tau", [0.51, 0.8, 2.0, 5.0])
def test_mrt_with_magic_parameter_is_exact(tau):
    # Exact up to round-off with the default rates: measured <= 1e-11 relative at Ma = 0.017.
    err, stress_err = poiseuille(Relaxation.mrt(tau), 1e-2)
    assert err <= 1e-8
    assert stress_err <= 1e-8


def test_energy_rates_away_from_s_nu_leave_a_residue_that_shrinks_with_forcing():
    # With Lallemand & Luo's energy rates the nonlinear equilibrium leaves an O(Ma^2) residue
    # (1.9e-7 at u_max = 1e-3, tau = 5); it shrinks as the square of the forcing.
    ll = Relaxation.mrt(5.0, s_e=1.19, s_eps=1.4)
    e_hi, _ = poiseuille(ll, 1e-3)
    e_lo, _ = poiseuille(ll, 1e-4)
    assert e_hi > 1e-8
    assert e_hi / e_lo == pytest.approx(100, rel=0.05)


@pytest.mark.parametrize("tau,least_error", [(2.0, 0.03), (5.0, 0.3)])
def test_bgk_misses_the_profile_at_large_tau(tau, least_error):
    # BGK's wall position moves with tau (Lambda = (tau - 1/2)^2 != 3/16): 4 % and 42 % errors.
    err, _ = poiseuille(Relaxation.bgk(tau), 1e-2)
    assert err > least_error
