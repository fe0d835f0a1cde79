"""Error estimates of the shear-cell convergence study (simulator/studies/shear_convergence)."""
import json
import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from simulator.studies import shear_convergence as sc

SPEC = {"cases": {"inertial": {"eta_f": 1e-3, "gamma_dot": 0.56, "sigma_s": 20.0,
                               "density_ratio": 2.5}},
        "sizes": {"small": {"setup": {"n_grains": 120, "length_x_d": 6.0}}},
        "d_over_dx": [6, 8, 12, 16], "settings": {"run": {"averaging_strain": 4.0}}}


def test_variants_cross_cases_sizes_and_resolutions():
    v = sc.variants(SPEC)
    assert sorted(v) == ["inertial_small_d12", "inertial_small_d16", "inertial_small_d6",
                         "inertial_small_d8"]
    case = v["inertial_small_d8"]["case_file"]
    assert case["run"] == {"averaging_strain": 4.0}
    assert case["setup"] == {"n_grains": 120, "length_x_d": 6.0}
    assert case["resolution"] == {"d_over_dx": 8.0} and "material" not in case
    assert case["physical"]["gamma_dot"] == 0.56


def test_each_boundary_is_a_variant_of_its_own_and_the_default_keeps_the_short_name():
    v = sc.variants({**SPEC, "boundaries": ["bounce_back", "interpolated"]})
    assert len(v) == 8
    assert v["inertial_small_d8"]["boundary"] == "bounce_back"
    assert "boundary" not in v["inertial_small_d8"]["case_file"]["resolution"]
    other = v["inertial_small_d8_interpolated"]
    assert other["boundary"] == "interpolated"
    assert other["case_file"]["resolution"] == {"d_over_dx": 8.0, "boundary": "interpolated"}
    with pytest.raises(ValueError, match="boundaries"):
        sc.variants({**SPEC, "boundaries": ["bouzidi"]})


def test_the_spec_with_both_boundaries_gives_valid_case_files():
    from simulator.scenes.shear_cell.settings import case_from_mapping
    for study in sc.variants({**SPEC, "boundaries": ["bounce_back", "interpolated"]}).values():
        case = case_from_mapping({k: v for k, v in study["case_file"].items() if k != "scene"})
        assert case.resolution.boundary.value == study["boundary"]


def test_richardson_recovers_order_and_limit_of_a_resolved_sequence():
    h = 1 / np.array([6.0, 8.0, 12.0, 16.0])
    q = 0.30 + 0.5 * h**1.5
    p, q0 = sc.richardson(h, q, np.full(4, 1e-5))
    assert p == pytest.approx(1.5, rel=1e-6)
    assert q0 == pytest.approx(0.30, abs=1e-9)


def test_richardson_declines_when_differences_are_within_the_noise_or_not_monotone():
    h = 1 / np.array([6.0, 8.0, 12.0, 16.0])
    q = 0.30 + 0.5 * h**1.5
    assert math.isnan(sc.richardson(h, q, np.full(4, 0.01))[0])  # differences ~ 0.005 < 2 bands
    wiggle = q + np.array([0, 0.01, -0.01, 0.01])
    assert math.isnan(sc.richardson(h, wiggle, np.full(4, 1e-5))[0])


def _table(mu, sem, wall):
    d = np.array([6.0, 8.0, 12.0, 16.0])
    return pd.DataFrame(dict(variant=[f"x_d{k:g}" for k in d], case="x", size="small",
                             averaging="long", status="ok", d_over_dx=d, h=1 / d,
                             wall_time_s=wall, mu=mu, mu_sem=sem, phi=0.8, phi_sem=1e-3,
                             Im=0.05, Im_sem=1e-3))


def test_assess_and_cheapest_pick_the_first_level_within_the_noise():
    # mu off by 0.05 at d/dx = 6, then within the noise (band ~ 0.014) from 8 on
    t = _table(mu=[0.35, 0.305, 0.30, 0.30], sem=[0.01] * 4, wall=[1.0, 2.0, 8.0, 20.0])
    a = sc.assess(t)
    assert a.loc[a.d_over_dx == 6, "mu_resolved"].item() == 1
    assert a.loc[a.d_over_dx == 8, "mu_resolved"].item() == 0
    assert a["mu_order"].isna().all()  # not resolved at the fine end: no Richardson
    best = sc.cheapest_unresolved(a, default_d_over_dx=8.0)
    assert best.d_over_dx.item() == 8 and best.wall_time_s.item() == 2.0
    assert best.default_within.item() == 1 and "within" in best.note.item()
    coarse = sc.cheapest_unresolved(a, default_d_over_dx=6.0)
    assert coarse.default_within.item() == 0 and "outside" in coarse.note.item()


def test_the_run_to_run_scatter_widens_the_band_and_unsteady_runs_are_left_out():
    """mu off by 0.05 at d/dx = 6 is resolved against block sems of 0.01, but not against a
    measured run-to-run scatter of 0.04 (band ~0.06 at 2 bands); a run flagged unsteady is
    kept in the table as such and not compared."""
    from simulator.analysis.scatter import Floor
    t = _table(mu=[0.35, 0.305, 0.30, 0.30], sem=[0.01] * 4, wall=[1.0, 2.0, 8.0, 20.0])
    t["steady"] = [1, 1, 0, 1]
    a = sc.assess(t, Floor(mu=0.04, phi=0.004, gamma_dot_rel=0.02, sigma_n_rel=0.02, source="test"))
    assert set(a.loc[a.d_over_dx == 12, "status"]) == {"unsteady"}
    assert a.loc[(a.d_over_dx == 6) & (a.status == "ok"), "mu_resolved"].item() == 0
    assert a.loc[(a.d_over_dx == 6) & (a.status == "ok"), "mu_band"].item() > 0.05


def test_boundaries_are_assessed_apart_and_compared_level_by_level():
    """Each boundary against its own finest level; the interpolated series, 0.02 below the
    staircase at every level, reads -0.02 in mu_vs_default with both sems in its band."""
    wall = [1.0, 2.0, 8.0, 20.0]
    staircase = _table(mu=[0.35, 0.305, 0.30, 0.30], sem=[0.01] * 4, wall=wall)
    interp = _table(mu=[0.33, 0.285, 0.28, 0.28], sem=[0.01] * 4, wall=[1.3 * w for w in wall])
    t = pd.concat([staircase.assign(boundary="bounce_back"),
                   interp.assign(boundary="interpolated")], ignore_index=True)
    a = sc.assess(t)
    other = a[a.boundary == "interpolated"].sort_values("d_over_dx")
    assert np.allclose(other["mu_reference"], 0.28)  # its own finest, not the staircase's
    assert np.allclose(other["mu_vs_default"], -0.02)
    assert np.allclose(other["mu_vs_default_band"], math.hypot(0.01, 0.01))
    assert a.loc[a.boundary == "bounce_back", "mu_vs_default"].isna().all()
    best = sc.cheapest_unresolved(a, default_d_over_dx=8.0)
    assert list(best.boundary) == ["bounce_back", "interpolated"]
    assert list(best.wall_time_s) == [2.0, 2.6]


def _fake_run(folder, strain, mu, start):
    folder.mkdir(parents=True)
    n = strain.size
    ts = xr.Dataset({"strain": ("time", strain), "mu": ("time", mu),
                     "phi": ("time", np.full(n, 0.8)), "I": ("time", np.full(n, 0.03)),
                     "Iv": ("time", np.full(n, 0.0008))})
    ts.to_netcdf(folder / "timeseries.nc")
    xr.Dataset({"steady_start_strain": ((), start), "steady": ((), 1)}).to_netcdf(folder / "steady.nc")
    (folder / "run.json").write_text(json.dumps({"wall_time": 3.0, "lbm_steps": 100}))
    (folder / "status.json").write_text(json.dumps({"status": "ok", "message": "",
                                                    "wall_time": 3.5}))


def test_collect_gives_long_and_short_windows_and_keeps_failures(tmp_path):
    strain = np.linspace(0, 5, 251)
    mu = np.where(strain < 1.0, 0.1, 0.3) + np.where(strain > 3.0, 0.02, 0.0)
    dirs = {}
    for name in sc.variants(SPEC):
        dirs[name] = tmp_path / name
        if name.endswith("d16"):
            dirs[name].mkdir()
            (dirs[name] / "status.json").write_text(json.dumps(
                {"status": "failed", "message": "density guard", "wall_time": 1.0}))
        else:
            _fake_run(dirs[name], strain, mu, start=1.0)
    t = sc.collect(dirs, SPEC)
    row = t[(t.variant == "inertial_small_d6") & (t.averaging == "short")].iloc[0]
    # short = first half of [1, 5]: strain 1 ... 3, where mu = 0.3 exactly
    assert row["mu"] == pytest.approx(0.3) and row["averaging_strain"] == pytest.approx(2.0, abs=0.05)
    long = t[(t.variant == "inertial_small_d6") & (t.averaging == "long")].iloc[0]
    assert 0.3 < long["mu"] < 0.32
    assert long["Im"] == pytest.approx(math.sqrt(0.03**2 + 2 * 0.0008))
    failed = t[t.variant == "inertial_small_d16"]
    assert set(failed.status) == {"failed"} and len(failed) == 2
    assessed = sc.assess(t)
    assert len(assessed) == len(t)


def test_figures_are_written(tmp_path):
    from simulator.analysis import convergence_figures as cf

    fluid = pd.DataFrame(dict(benchmark=["drag"] * 3 + ["poiseuille"] * 2, level=[8, 16, 32, 8, 16],
                              error=[0.04, 0.012, 0.011, 1e-14, 2e-13],
                              wall_time_s=[0.1, 0.5, 5.0, 0.01, 0.05]))
    assert cf.fluid_figure(fluid, tmp_path / "f.png").stat().st_size > 1000
    t = _table(mu=[0.35, 0.305, 0.30, 0.30], sem=[0.01] * 4, wall=[1.0, 2.0, 8.0, 20.0])
    assert cf.shear_figure(sc.assess(t), tmp_path / "s.png").stat().st_size > 1000
    both = pd.concat([t.assign(boundary="bounce_back"), t.assign(boundary="interpolated")],
                     ignore_index=True)
    assert cf.shear_figure(sc.assess(both), tmp_path / "b.png").stat().st_size > 1000
