"""The run-to-run scatter of replicated cases (simulator.analysis.scatter), on fake packings."""
import json

import numpy as np
import pytest
import xarray as xr

from simulator.analysis import scatter


def packing(folder, mu, phi, gamma_dot=1.0, sigma_n=50.0, steady=1, homogeneous=1, status="ok"):
    folder.mkdir(parents=True)
    (folder / "status.json").write_text(json.dumps({"status": status}))
    xr.Dataset({"mu": ((), mu), "phi": ((), phi), "gamma_dot": ((), gamma_dot),
                "sigma_n": ((), sigma_n), "steady": ((), steady),
                "homogeneous": ((), homogeneous)}).to_netcdf(folder / "steady.nc")
    return folder / "status.json"


def test_the_pooled_std_is_that_of_the_usable_packings(tmp_path):
    a = [packing(tmp_path / f"a{k}", mu, 0.80 + 0.01 * k, gamma_dot=g)
         for k, (mu, g) in enumerate([(0.30, 1.0), (0.32, 1.1), (0.34, 0.9)])]
    b = [packing(tmp_path / f"b{k}", mu, 0.78) for k, mu in enumerate([0.50, 0.54])]
    b.append(packing(tmp_path / "b_unsteady", 0.90, 0.60, steady=0))  # not counted
    b.append(packing(tmp_path / "b_failed", 0.90, 0.60, status="failed"))  # not counted
    ds = scatter.run_to_run_scatter({"a": a, "b": b})
    assert list(ds["packings"].values) == [3, 2]
    # pooled: (2 * 0.02^2 + 1 * (0.04 / sqrt 2)^2) / 3 for mu (std a 0.02, std b 0.02828)
    expected = np.sqrt((2 * 0.02**2 + 1 * 0.0008) / 3)
    assert float(ds["mu_scatter"]) == pytest.approx(expected, rel=1e-12)
    assert float(ds["mu_scatter_dof"]) == 3
    # gamma_dot is relative: std 0.1 over a mean of 1.0 in a; 0 in b
    assert float(ds["gamma_dot_scatter"]) == pytest.approx(np.sqrt(2 * 0.1**2 / 3), rel=1e-12)
    floor = scatter.floor(ds)
    assert floor.mu == pytest.approx(expected) and "a, b" in floor.source and "3 degrees" in floor.source


def test_without_two_usable_packings_there_is_no_floor(tmp_path):
    one = [packing(tmp_path / "a0", 0.3, 0.8), packing(tmp_path / "a1", 0.3, 0.8, steady=0)]
    floor = scatter.floor(scatter.run_to_run_scatter({"a": one}))
    assert np.isnan(floor.mu) and floor.source.startswith("none")
    assert scatter.floor(None).source.startswith("none: no case was replicated")


def test_the_scatter_file_follows_the_output_contract(tmp_path, assert_documented,
                                                      assert_cf_compliant):
    ds = scatter.run_to_run_scatter({"a": [packing(tmp_path / f"a{k}", 0.3 + 0.01 * k, 0.8)
                                           for k in range(3)]})
    path = scatter.write_scatter(ds, tmp_path / "scatter.nc")
    back = scatter.open_scatter(path)
    assert_documented(back, "scatter.nc")
    assert_cf_compliant(path)
    assert scatter.floor(back).mu == pytest.approx(0.01)
