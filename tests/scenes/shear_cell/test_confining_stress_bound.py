"""The confining-stress bound sigma_s / (rho_f c_s^2) <= CONFINING_STRESS_MAX (simulator.units).

Seen in the default campaign: slow shear of low-viscosity fluids (large dt, so a low lattice
sound speed in SI) at sigma_s / (rho c_s^2) = 0.18 ... 0.80 was stopped by the density guard
after 5000-14000 steps. Reproduced here at small size (60 grains, d/dx = 6): 10 eta_w at
0.28 s-1 and 120 Pa, planned without the bound (ratio 1.0), is caught by the grain guard
within ~700 steps; with it (dt 7.5x smaller) the same case runs with |rho - 1| ~ 1 %."""
import pytest

from simulator import units
from simulator.scenes.shear_cell.settings import Case, Physical, Resolution, Run, Setup
from simulator.coupling.step import GrainInstabilityError
from simulator.lbm.monitor import InstabilityError
from simulator.scenes import shear_cell
from simulator.scenes.interface import silent
from simulator.scenes.shear_cell.plan import estimated_column_height, plan_lattice

CASE = Case(Physical(eta_f=0.01, gamma_dot=0.28, sigma_s=120.0, density_ratio=2.5),
            setup=Setup(n_grains=60, length_x_d=8.0), resolution=Resolution(d_over_dx=6.0),
            run=Run(excluded_layers=2, sample_strain=0.05, ramp_strain=0.1, transient_strain=0.1,
                    averaging_strain=0.3))


def _ratio(lat):
    c_s = lat.units.dx_si / lat.units.dt_si * units.CS_LU
    return CASE.physical.sigma_s / (CASE.physical.rho_f * c_s**2)


def test_the_bound_sets_the_time_step():
    lat, *_ = plan_lattice(CASE, estimated_column_height(CASE))
    assert _ratio(lat) == pytest.approx(units.CONFINING_STRESS_MAX)


def test_without_the_bound_the_case_is_caught_by_a_guard(tmp_path, without_stress_bound):
    lat, *_ = plan_lattice(CASE, estimated_column_height(CASE))
    assert _ratio(lat) > 0.5
    with pytest.raises((InstabilityError, GrainInstabilityError), match="exceeds"):
        shear_cell.run(CASE, tmp_path, progress=silent)
    assert not (tmp_path / "steady.nc").exists()


def test_with_the_bound_the_same_case_runs(tmp_path):
    rec = shear_cell.run(CASE, tmp_path, progress=silent)
    # measured 0.010; the guard stops at 0.1
    assert rec["monitor"]["rho_dev_max"] < 0.05
