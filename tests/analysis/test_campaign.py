"""Aggregation of steady.nc files into the campaign Dataset, and its error paths."""

import json

import numpy as np
import pytest
import xarray as xr

import _synthetic_cases as syn
import simulator
from simulator.analysis import campaign, fits, layout
from simulator.analysis.layout import LayoutError


def _one_case(tmp_path, name="c0", **kw):
    rng = np.random.default_rng(0)
    values, attrs = syn.make_case("g", 1e-3, 1.0, 50.0, 2.5, rng, 0.004, 0.0008)
    return syn.write_steady(tmp_path / name / "steady.nc", name, values, attrs, **kw)


def test_campaign_has_case_dimension_coordinates_and_units(synthetic_paths, synthetic_campaign):
    ds = synthetic_campaign
    assert ds.sizes["case"] == len(synthetic_paths)
    for name in (*layout.CONTROL_PARAMETERS, "group"):
        assert name in ds.coords and ds[name].dims == ("case",)
    for name, units in layout.expected_units().items():
        if name in ds:
            assert ds[name].attrs["units"] == units, name
            assert ds[name].attrs["long_name"]
    for q in ("phi", "mu", "sigma_n", "gamma_dot", "a_c", "Z"):
        for suffix in ("", "_std", "_sem"):
            assert q + suffix in ds
    for cost in ("wall_time", "lbm_steps", "dem_steps"):
        assert cost in ds
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert ds.attrs["simulator_version"] == simulator.__version__


def test_values_survive_aggregation(synthetic_paths, synthetic_campaign):
    with xr.open_dataset(synthetic_paths[5]) as one:
        case = one.attrs["case"]
        row = synthetic_campaign.sel(case=case)
        assert float(row["mu"]) == float(one["mu"])
        assert float(row["eta_f"]) == one.attrs["eta_f"]
        assert str(row["group"].values) == one.attrs["group"]


def test_write_and_reopen_with_failures(tmp_path, synthetic_paths):
    run = tmp_path / "bad" / "run.json"
    run.parent.mkdir()
    run.write_text(json.dumps({"status": "refused", "message": "tau 0.5001 below the window"}))
    ok = tmp_path / "ok" / "run.json"
    ok.parent.mkdir()
    ok.write_text(json.dumps({"case": "ok", "status": "ok"}))
    failed = tmp_path / "failed.json"
    failed.write_text(json.dumps([{"case": "blown", "message": "NaN in f at step 1200"}]))
    ds = campaign.aggregate(synthetic_paths[:8], failure_paths=[run, ok, failed])
    path = campaign.write_campaign(ds, tmp_path / "campaign.nc")
    assert not list(tmp_path.glob(".campaign.nc.*"))  # no temporary left behind
    back = campaign.open_campaign(path)
    table = campaign.failures_table(back)
    assert [(f["case"], f["status"]) for f in table] == [("bad", "refused"), ("blown", "failed")]
    assert "tau 0.5001" in table[0]["message"]
    assert back.sizes["case"] == 8


def test_failure_mapping_form(tmp_path):
    f = tmp_path / "failed.json"
    f.write_text(json.dumps({"c7": "timeout after 3600 s"}))
    assert campaign.read_failures([f]) == [
        {"case": "c7", "status": "failed", "message": "timeout after 3600 s"}]


def test_missing_units_is_an_error_naming_file_and_variable(tmp_path):
    p = _one_case(tmp_path, drop_units=("phi_sem",))
    with pytest.raises(LayoutError, match=r"steady\.nc.*'phi_sem'.*units"):
        campaign.aggregate([p])


def test_wrong_units_is_an_error(tmp_path):
    p = _one_case(tmp_path, bad_units={"sigma_n": "kPa"})
    with pytest.raises(LayoutError, match=r"steady\.nc.*'sigma_n'.*'kPa'.*'Pa'"):
        campaign.load_case(p)


def test_missing_required_variable_is_an_error(tmp_path):
    rng = np.random.default_rng(0)
    values, attrs = syn.make_case("g", 1e-3, 1.0, 50.0, 2.5, rng, 0.004, 0.0008)
    del values["gamma_dot_sem"]
    p = syn.write_steady(tmp_path / "c" / "steady.nc", "c", values, attrs)
    with pytest.raises(LayoutError, match="gamma_dot_sem"):
        campaign.load_case(p)


def test_missing_case_parameter_is_an_error(tmp_path):
    rng = np.random.default_rng(0)
    values, attrs = syn.make_case("g", 1e-3, 1.0, 50.0, 2.5, rng, 0.004, 0.0008)
    del attrs["rho_s"]
    p = syn.write_steady(tmp_path / "c" / "steady.nc", "c", values, attrs)
    with pytest.raises(LayoutError, match="rho_s"):
        campaign.load_case(p)


def test_contradictory_inputs_are_errors(tmp_path):
    a = _one_case(tmp_path, "c0")
    with pytest.raises(LayoutError, match="already read"):
        campaign.aggregate([a, a])
    with pytest.raises(LayoutError, match="has results"):
        campaign.aggregate([a], failures=[{"case": "c0", "message": "x"}])


def test_optional_variable_missing_in_one_case_is_nan_and_listed(tmp_path):
    a = _one_case(tmp_path, "c0")
    rng = np.random.default_rng(1)
    values, attrs = syn.make_case("g", 1e-3, 2.0, 50.0, 2.5, rng, 0.004, 0.0008)
    for s in ("", "_std", "_sem"):
        del values["Z" + s]
    b = syn.write_steady(tmp_path / "c1" / "steady.nc", "c1", values, attrs)
    ds = campaign.aggregate([a, b])
    assert np.isnan(ds["Z"].sel(case="c1")) and np.isfinite(ds["Z"].sel(case="c0"))
    assert "Z: c1" in ds.attrs["missing_variables"]


def test_only_failures_gives_an_empty_campaign(tmp_path):
    ds = campaign.aggregate([], failures=[{"case": "c0", "status": "refused", "message": "m"}])
    assert ds.sizes["case"] == 0 and ds.sizes["failed_case"] == 1
    campaign.write_campaign(ds, tmp_path / "campaign.nc")


def test_shared_settings_become_attributes_and_differing_ones_are_named(tmp_path):
    rng = np.random.default_rng(0)
    paths = []
    for name, gap in (("c0", 0.25), ("c1", 0.125)):
        values, attrs = syn.make_case("g", 1e-3, 1.0, 50.0, 2.5, rng, 0.004, 0.0008)
        attrs.update(resolution_d_over_dx=8.0, resolution_gap_d=gap, setup_drive="rough_top")
        paths.append(syn.write_steady(tmp_path / name / "steady.nc", name, values, attrs))
    ds = campaign.aggregate(paths)
    campaign.write_campaign(ds, tmp_path / "campaign.nc")
    back = campaign.open_campaign(tmp_path / "campaign.nc")
    assert back.attrs["resolution_d_over_dx"] == 8.0 and back.attrs["setup_drive"] == "rough_top"
    assert "resolution_gap_d" not in back.attrs
    assert back.attrs["settings_differing"] == "resolution_gap_d"


def test_the_campaign_and_its_fits_follow_the_output_contract(synthetic_campaign, synthetic_fits,
                                                             assert_documented, assert_cf_compliant,
                                                             tmp_path):
    assert_documented(synthetic_fits, "fits.nc")
    assert_documented(synthetic_campaign, "campaign.nc")
    assert_cf_compliant(campaign.write_campaign(synthetic_campaign, tmp_path / "campaign.nc"))
    assert_cf_compliant(fits.write_fits(synthetic_fits, tmp_path / "fits.nc"))
