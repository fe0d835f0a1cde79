"""Light grains near tau_min: seen in the default campaign, caught by the density guard.

The campaign case 5 eta_w, 2.8 s-1, 50 Pa runs at tau = 0.507 for r = 1.5 ... 3 but, with
r = rho_s / rho_f = 0.5 and the energy moments relaxed at s_nu (bulk_rate: null), its density
excursions pass 0.1 after ~2000 lattice steps and the run is stopped (a failed case in the
report, not a silent result). Reproduced on the campaign's cell with shorter strains and
excluded layers: stopped after ~3700 steps (~5 s). With the default bulk rate 1.5 (more damping
of the acoustic modes, tests/coupling/test_undriven_packing.py) the same cell runs through, and
so does the campaign case."""
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr

from simulator.scenes.shear_cell.settings import Case, Physical, Resolution, Run
from simulator.lbm.monitor import InstabilityError
from simulator.scenes import shear_cell
from simulator.scenes.interface import silent
from simulator.scenes.shear_cell.plan import estimated_column_height, plan_lattice

CASE = Case(Physical(eta_f=0.005, gamma_dot=2.8, sigma_s=50.0, density_ratio=0.5),
            run=Run(excluded_layers=2, sample_strain=0.05, ramp_strain=0.2,
                    transient_strain=0.2, averaging_strain=1.0))


def test_the_cell_is_near_tau_min():
    lat, *_ = plan_lattice(CASE, estimated_column_height(CASE))
    assert lat.tau < 0.51


def test_light_grains_near_tau_min_with_s_nu_are_stopped_by_the_density_guard(tmp_path):
    case = replace(CASE, resolution=Resolution(bulk_rate=None))
    with pytest.raises(InstabilityError, match="density deviation .* exceeds the bound 0.1"):
        shear_cell.run(case, tmp_path, progress=silent)
    assert not (tmp_path / "steady.nc").exists() and not (tmp_path / "run.json").exists()


def test_light_grains_near_tau_min_run_through_with_the_default_bulk_rate(tmp_path):
    shear_cell.run(CASE, tmp_path, progress=silent)
    with xr.open_dataset(tmp_path / "steady.nc") as steady:
        assert np.isfinite(steady["mu"].values) and np.isfinite(steady["phi"].values)
        assert steady.attrs["resolution_bulk_rate"] == 1.5
