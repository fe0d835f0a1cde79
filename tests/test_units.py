"""SI <-> lattice conversion and the refusals of the stability window."""
import math

import pytest

from simulator import units
from simulator.units import LatticeUnits, StabilityError, StabilityWindow, fluid_lattice, fluid_lattice_from_tau

WATER = dict(d_si=2.5e-3, nu_si=1e-6, rho_si=1000.0)


def test_round_trips():
    u = LatticeUnits(dx_si=3e-4, dt_si=2e-5, rho_si=1000.0)
    for to_lu, to_si, value in [(u.length_lu, u.length_si, 0.031), (u.time_lu, u.time_si, 1.7),
                                (u.velocity_lu, u.velocity_si, 0.2), (u.nu_lu, u.nu_si, 1e-6),
                                (u.density_lu, u.density_si, 2500.0), (u.stress_lu, u.stress_si, 20.0),
                                (u.force_lu, u.force_si, 1e-3), (u.force_density_lu, u.force_density_si, 9.81e3)]:
        assert to_si(to_lu(value)) == pytest.approx(value, rel=1e-14)
    assert u.density_lu(1000.0) == 1.0


def test_mach_bound_sets_the_time_step_and_tau():
    lat = fluid_lattice(**WATER, d_over_dx=24, u_max_si=0.05)
    dx = 2.5e-3 / 24
    assert lat.units.dx_si == pytest.approx(dx)
    assert lat.mach == pytest.approx(units.MACH_MAX)  # dt at the Mach bound
    assert lat.tau == pytest.approx(0.5 + 3 * 1e-6 * lat.units.dt_si / dx**2)
    assert lat.units.nu_lu(1e-6) == pytest.approx((lat.tau - 0.5) / 3)
    assert all(v >= 0 for v in lat.margins.values())


def test_tau_max_bounds_the_time_step_of_viscous_fluids():
    lat = fluid_lattice(d_si=2.5e-3, nu_si=2.5e-3, rho_si=1000.0, d_over_dx=8, u_max_si=0.01)
    assert lat.tau == pytest.approx(units.TAU_MAX)
    assert lat.mach < units.MACH_MAX


def test_tau_below_tau_min_is_refused_with_the_resolution_that_fixes_it():
    with pytest.raises(StabilityError, match=r"tau = .* below tau_min .* d/dx >= ([\d.]+)") as err:
        fluid_lattice(**WATER, d_over_dx=8, u_max_si=0.17)
    needed = float(err.value.args[0].split("d/dx >= ")[1].split()[0])
    # The named fix works, and is the smallest: a little below it is refused again.
    assert fluid_lattice(**WATER, d_over_dx=needed, u_max_si=0.17).tau >= units.TAU_MIN
    with pytest.raises(StabilityError):
        fluid_lattice(**WATER, d_over_dx=needed * 0.99, u_max_si=0.17)


def test_requested_tau_with_too_high_mach_is_refused_with_both_fixes():
    with pytest.raises(StabilityError, match=r"Mach = .* exceeds Mach_max .* tau <= ([\d.]+), or d/dx >= ([\d.]+)") as err:
        fluid_lattice_from_tau(**WATER, d_over_dx=8, tau=0.8, u_max_si=0.02)
    msg = err.value.args[0]
    tau_ok = float(msg.split("tau <= ")[1].split(",")[0])
    d_ok = float(msg.split("d/dx >= ")[1].rstrip("."))
    assert fluid_lattice_from_tau(**WATER, d_over_dx=8, tau=tau_ok, u_max_si=0.02).mach <= units.MACH_MAX * (1 + 1e-12)
    assert fluid_lattice_from_tau(**WATER, d_over_dx=d_ok, tau=0.8, u_max_si=0.02).mach <= units.MACH_MAX * (1 + 1e-12)
    # Where lowering tau would leave the window, only the resolution is offered.
    with pytest.raises(StabilityError, match=r"would cross tau_min .* d/dx >= "):
        fluid_lattice_from_tau(**WATER, d_over_dx=8, tau=0.8, u_max_si=0.17)
    with pytest.raises(StabilityError, match="outside the window"):
        fluid_lattice_from_tau(**WATER, d_over_dx=8, tau=0.501, u_max_si=0.0)


@pytest.mark.parametrize("key,value", [("nu_si", -1e-6), ("nu_si", 0.0), ("d_over_dx", 0),
                                       ("rho_si", float("nan")), ("d_si", "big")])
def test_bad_physical_input_names_the_parameter(key, value):
    kwargs = dict(**WATER, d_over_dx=8, u_max_si=0.01)
    kwargs[key] = value
    with pytest.raises(ValueError, match=key):
        fluid_lattice(**kwargs)


def test_bad_window_is_refused():
    with pytest.raises(ValueError, match="tau_min"):
        StabilityWindow(tau_min=0.5)
    with pytest.raises(ValueError, match="mach_max"):
        StabilityWindow(mach_max=1.5)
    assert math.isclose(units.CS_LU, 1 / math.sqrt(3))


def test_requested_tau_above_tau_max_is_refused():
    with pytest.raises(StabilityError, match=r"tau = 7 lies outside the window \[0.505, 5.0\]"):
        fluid_lattice_from_tau(**WATER, d_over_dx=8, tau=7.0, u_max_si=0.0)


def test_viscous_stress_bound_limits_the_time_step_of_sheared_viscous_fluids():
    kw = dict(d_si=2.5e-3, nu_si=1e-4, rho_si=1000.0, d_over_dx=6, u_max_si=0.05)
    free = fluid_lattice(**kw)
    bound = fluid_lattice(**kw, gamma_dot_si=1.0)
    assert bound.units.dt_si < free.units.dt_si
    dt, dx = bound.units.dt_si, bound.units.dx_si
    assert 3 * bound.units.nu_lu(1e-4) * 1.0 * dt == pytest.approx(units.VISCOUS_STRESS_MAX, rel=1e-9)
    with pytest.raises(ValueError, match="gamma_dot_si"):
        fluid_lattice(**kw, gamma_dot_si=-1.0)


def _stress_ratios(lat, nu_si, gamma_dot_si, stress_si):
    """(viscous, confining) stress ratios of a lattice, each over its own bound."""
    dt, dx, rho = lat.units.dt_si, lat.units.dx_si, lat.units.rho_si
    return (3 * nu_si * gamma_dot_si * dt**2 / dx**2 / units.VISCOUS_STRESS_MAX,
            3 * stress_si * dt**2 / (rho * dx**2) / units.CONFINING_STRESS_MAX)


def test_combined_stress_bound_caps_the_sum_of_the_two_stress_ratios():
    # 0.2 Pa s at 0.56 s-1 and 50 Pa, d/dx = 8: with the two bounds alone the viscous ratio is
    # at its bound and the confining one at 0.89 of it (sum 1.89; stopped by the density guard
    # in the 0.6.0 campaign). The combined bound scales both down to sum to 1.25.
    kw = dict(d_si=2.5e-3, d_over_dx=8, nu_si=2e-4, rho_si=1000.0, u_max_si=0.01,
              gamma_dot_si=0.56, stress_si=50.0)
    apart = fluid_lattice(**kw, window=units.StabilityWindow(combined_stress_max=1e9))
    visc, conf = _stress_ratios(apart, 2e-4, 0.56, 50.0)
    assert visc == pytest.approx(1.0) and conf == pytest.approx(0.893, abs=0.001)
    both = fluid_lattice(**kw)
    assert sum(_stress_ratios(both, 2e-4, 0.56, 50.0)) == pytest.approx(units.COMBINED_STRESS_MAX)
    assert both.units.dt_si < apart.units.dt_si
    # water at 0.56 s-1, 20 Pa: the viscous ratio is tiny, the sum stays below 1.25 and dt is
    # that of the confining bound alone
    water = dict(kw, nu_si=1e-6, stress_si=20.0)
    assert (fluid_lattice(**water).units.dt_si
            == fluid_lattice(**water, window=units.StabilityWindow(combined_stress_max=1e9)).units.dt_si)
    with pytest.raises(ValueError, match="combined_stress_max"):
        units.StabilityWindow(combined_stress_max=0.9)


def test_combined_stress_bound_names_itself_when_it_refuses():
    # a moderately viscous fluid at both bounds with a tau_min raised above the tau it gives
    window = units.StabilityWindow(tau_min=1.4)
    with pytest.raises(StabilityError, match=r"combined stress bound.*d/dx >= "):
        fluid_lattice(d_si=2.5e-3, d_over_dx=8, nu_si=2e-4, rho_si=1000.0, u_max_si=0.01,
                      gamma_dot_si=0.56, stress_si=50.0, window=window)


def test_confining_stress_bound_limits_the_time_step_and_names_itself_when_it_refuses():
    from simulator.units import CONFINING_STRESS_MAX, CS_LU, StabilityError, fluid_lattice

    kw = dict(d_si=2.5e-3, d_over_dx=8, nu_si=1e-5, rho_si=1000.0, u_max_si=0.01)
    free = fluid_lattice(**kw)
    bound = fluid_lattice(**kw, stress_si=120.0)
    c_s = bound.units.dx_si / bound.units.dt_si * CS_LU
    assert bound.units.dt_si < free.units.dt_si
    assert 120.0 / (1000.0 * c_s**2) == pytest.approx(CONFINING_STRESS_MAX)
    # water at 110 Pa: tau - 1/2 = nu (3 beta rho / sigma)^(1/2) / dx = 0.0037 < 0.005
    with pytest.raises(StabilityError, match="confining-stress bound.*d/dx >= 10.7"):
        fluid_lattice(**{**kw, "nu_si": 1e-6}, stress_si=110.0)
