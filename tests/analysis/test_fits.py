"""The fits recover the constants the synthetic campaign was generated with (eqs. 1-3, 6, 7).

Tolerances: the synthetic noise (σμ = 0.004, σΦ = 0.0008, written as the sem) sets the expected
parameter errors; the fit reports them (covariance, bootstrap). We require |fit − truth| below
4 reported σ — a deviation that a correct fit shows with probability ~1e-4 — and below an
absolute bound derived from the noise, so that an inflated error cannot hide a biased fit.
"""

import csv

import numpy as np
import pytest
import xarray as xr

import _synthetic_cases as syn
from simulator import rheology
from simulator.analysis import campaign, figures, fits, fitting, lsq, paper
from simulator.analysis.lsq import FitError

# Absolute bounds: σ/√n with n ≈ 60 cases gives ~5e-4 in μ and ~1e-4 in Φ per "average"
# level; parameters of a 3-parameter law are a few times less well determined. 5 times the
# errors the covariance reports on this design (μc 0.0018, δμ 0.009, b 0.007, Φc 0.0002,
# a 0.002..0.006, αv 0.03) gives these bounds.
ABS_BOUND = {"alpha_v": 0.15, "mu_c": 0.01, "delta_mu": 0.05, "b": 0.035, "phi_c": 0.001,
             "a": 0.03, "cn_a": 0.03, "cn_phi_c": 0.001, "cn_exponent": 0.1,
             "ct_mu_c": 0.05, "ct_delta_mu": 0.15, "ct_b": 0.12, "ct_exponent": 0.1}
TRUTH = {**syn.TRUE, "cn_a": syn.TRUE["a"], "cn_phi_c": syn.TRUE["phi_c"], "cn_exponent": 2.0,
         "ct_mu_c": syn.TRUE["mu_c"], "ct_delta_mu": syn.TRUE["delta_mu"], "ct_b": syn.TRUE["b"],
         "ct_exponent": 2.0}


@pytest.mark.parametrize("name", list(TRUTH))
def test_constants_are_recovered(synthetic_fits, name):
    f = synthetic_fits
    value, err = float(f[name]), float(f[name + "_err"])
    assert np.isfinite(value) and np.isfinite(err) and err > 0, f[name].attrs
    assert abs(value - TRUTH[name]) < 4 * err, (name, value, err)
    assert abs(value - TRUTH[name]) < ABS_BOUND[name], (name, value)


def test_errors_are_consistent_with_the_noise(synthetic_fits):
    f = synthetic_fits
    # The sem equals the noise, so χ²/ν ≈ 1 (the floor makes it 0.94): with ν ≈ 60 its own
    # spread is (2/ν)^½ ≈ 0.18, so [0.5, 1.5] is a ~3σ band.
    for name in ("mu_c", "phi_c"):
        redchi2 = f[name].attrs["chi2"] / f[name].attrs["dof"]
        assert 0.5 < redchi2 < 1.5, (name, redchi2)
    # Covariance and bootstrap errors estimate the same spread; with 40 resamples they agree to
    # within a factor 3 (the bootstrap also carries the αv uncertainty).
    for name in ("alpha_v", "mu_c", "delta_mu", "b", "phi_c", "a"):
        ratio = float(f[name + "_err_boot"]) / float(f[name + "_err_cov"])
        assert 1 / 3 < ratio < 3, (name, ratio)
    lo, hi = float(f["alpha_v_lower"]), float(f["alpha_v_upper"])
    assert lo < float(f["alpha_v"]) < hi


def test_Im_collapses_better_than_I_or_Iv_alone(synthetic_fits):
    f = synthetic_fits
    for q, noise in (("mu", 0.004), ("phi", 0.0008)):
        rms_Im = float(f[f"collapse_rms_Im_{q}"])
        # About the true law the scatter is the noise itself (up to ~10 % on 60 cases).
        assert rms_Im < 1.3 * noise, (q, rms_Im)
        for other in ("I", "Iv"):
            assert float(f[f"collapse_rms_{other}_{q}"]) > 3 * rms_Im, (q, other)


@pytest.mark.parametrize("alpha_v", [0.5, 6.0])
def test_another_alpha_v_and_other_constants_are_recovered(tmp_path, alpha_v):
    # Not the paper's numbers: the fit must follow the data, not its priors.
    consts = {"mu_c": 0.35, "delta_mu": 0.6, "b": 0.4, "phi_c": 0.78, "a": 1.1}
    paths = syn.write_campaign(tmp_path, seed=3, alpha_v=alpha_v, consts=consts)
    f = fits.fit_campaign(campaign.aggregate(paths), n_boot=0)
    assert abs(float(f["alpha_v"]) - alpha_v) < 4 * float(f["alpha_v_err"])
    assert abs(float(f["alpha_v"]) / alpha_v - 1) < 0.15
    for name, true in consts.items():
        assert abs(float(f[name]) - true) < 4 * float(f[name + "_err"]), name


def test_fixed_alpha_v_is_recorded_as_fixed_without_an_error(synthetic_campaign):
    f = fits.fit_campaign_or_fixed_alpha(synthetic_campaign, alpha_v=2.0, n_boot=0)
    assert float(f["alpha_v"]) == 2.0 and np.isnan(float(f["alpha_v_err_cov"]))
    assert f["alpha_v"].attrs["status"] == "fixed"
    assert f["alpha_v"].attrs["status_reason"] == "fixed by the campaign config (fit.alpha_v)"
    assert "fixed" in f.attrs["alpha_v_method"]


def test_too_few_cases_raise(synthetic_campaign):
    with pytest.raises(FitError, match="need at least 7"):
        fits.fit_campaign(synthetic_campaign.isel(case=slice(0, 5)), n_boot=0)
    with pytest.raises(FitError, match="need at least 4"):
        fits.fit_campaign(synthetic_campaign.isel(case=slice(0, 3)), alpha_v=2.0, n_boot=0)


def test_unconstrained_alpha_v_raises_with_a_reason(tmp_path):
    # Only inertial flows (water, St ≫ αv): Im ≈ I for any small αv, the data cannot fix it.
    params = [("water", 1e-3, g, s, 2.5) for g in (1.0, 3.0, 5.6) for s in (20.0, 60.0, 120.0)]
    paths = syn.write_campaign(tmp_path, params=params)
    with pytest.raises(FitError, match="alpha_v"):
        fits.fit_campaign(campaign.aggregate(paths), n_boot=0)


@pytest.mark.parametrize("flag,reason", [("homogeneous", "not homogeneous"), ("steady", "not steady")])
def test_non_homogeneous_or_non_steady_cases_are_excluded(tmp_path, flag, reason):
    paths = syn.write_campaign(tmp_path, seed=4)
    ds = campaign.aggregate(paths)
    ds[flag] = ("case", np.ones(ds.sizes["case"]))
    ds[flag][0] = 0
    ds["mu"][0] = 5.0  # a shear band or a transient gives garbage; it must not enter the fits
    f = fits.fit_campaign(ds, n_boot=0)
    assert f.attrs["n_cases_fitted"] == ds.sizes["case"] - 1
    assert f"{ds['case'].values[0]}: {reason}" in f.attrs["excluded_cases"]
    assert abs(float(f["mu_c"]) - syn.TRUE["mu_c"]) < 0.01


def test_fits_file_layout(tmp_path, synthetic_fits):
    path = fits.write_fits(synthetic_fits, tmp_path / "fits.nc")
    back = fits.open_fits(path)
    for name in ("alpha_v", "mu_c", "delta_mu", "b", "phi_c", "a"):
        for suffix in ("", "_err", "_paper"):
            assert back[name + suffix].attrs["units"] == "1"
    assert float(back["mu_c_paper"]) == 0.280 and float(back["phi_c_paper"]) == 0.8123
    for q in ("mu", "phi"):
        for x in ("Im", "I", "Iv"):
            assert f"collapse_rms_{x}_{q}" in back
    assert back.attrs["Conventions"] == "CF-1.10"
    rows = {r["name"]: r for r in paper.compare_with_paper(back)}
    assert rows["mu_c"]["within_tolerance"] and rows["alpha_v"]["within_tolerance"]


def test_a_constant_whose_error_is_wider_than_its_tolerance_is_not_determined(synthetic_fits):
    # b: paper 0.246 +- 30 %, a half-width of 0.0738. The measured case: delta_mu and b with
    # errors of 1.4-5.8 where Im << b (the whole case table at gap_d = 1/6 and 1/7).
    f = synthetic_fits.copy()
    half_width = 0.30 * 0.246
    for err, determined in ((2.0 * half_width, False), (0.5 * half_width, True)):
        f["b_err"] = err
        rows = {r["name"]: r for r in paper.compare_with_paper(f)}
        assert rows["b"]["determined"] is determined
        assert rows["b"]["tolerance_half_width"] == pytest.approx(half_width)
    # the interval [1, 4] of alpha_v has a half-width of 1.5
    f["alpha_v_err"] = 1.6
    assert not {r["name"]: r for r in paper.compare_with_paper(f)}["alpha_v"]["determined"]


def test_the_bootstrap_percentiles_bracket_the_fit_on_a_normal_sample(synthetic_fits):
    # On the synthetic campaign the bootstrap is close to normal: its central 68 % holds the
    # fitted value and is about two of its std wide. 40 resamples know the 16th and 84th
    # percentiles only to ~±0.4 std, hence the factor-1.6 band around 2.
    f = synthetic_fits
    for name in ("alpha_v", "mu_c", "delta_mu", "b", "phi_c", "a"):
        lo, hi = float(f[name + "_boot_lower"]), float(f[name + "_boot_upper"])
        std = float(f[name + "_err_boot"])
        assert lo < float(f[name]) < hi, (name, lo, float(f[name]), hi)
        assert 2 / 1.6 < (hi - lo) / std < 2 * 1.6, (name, (hi - lo) / std)


def _with_bootstrap_of_b(f, sample):
    """f with b's bootstrap replaced by ``sample``, as fit_campaign records it."""
    f = f.copy()
    f["b_err_boot"] = f["b_err"] = float(np.std(sample, ddof=1))
    f["b_boot_lower"], f["b_boot_upper"] = np.percentile(sample, fitting.BOOT_PERCENTILES)
    return f


def test_a_skewed_bootstrap_that_lies_wholly_outside_the_band_misses(tmp_path, synthetic_fits):
    # The shape measured on the start-eq3 campaign of 0.6.3: b = 0.44, with most resamples
    # near it and a long tail towards the linear limit (std 0.72, central 68 % 0.39-1.41).
    # A lognormal above 0.36 has that shape. Its std exceeds the tolerance's half-width, 0.074,
    # so b is not determined, but its 16th percentile lies above the band's top, 0.320.
    rng = np.random.default_rng(0)
    skewed = 0.36 + rng.lognormal(np.log(0.1), 1.5, 2000)
    f = _with_bootstrap_of_b(synthetic_fits, skewed)
    f["b"] = 0.44
    row = {r["name"]: r for r in paper.compare_with_paper(f)}["b"]
    assert not row["determined"] and row["boot_excludes"]
    assert row["boot_lower"] > row["band_upper"] == pytest.approx(0.246 * 1.3)
    verdict = {r["name"]: r for r in csv.DictReader(
        figures.constants_table(f, tmp_path / "c.csv").open())}["b"]["verdict"]
    assert verdict.startswith("misses the tolerance: its error") and "wholly above the band" in verdict
    # The same std about the paper's value, symmetric: the 68 % overlaps the band; not determined
    symmetric = 0.246 + float(np.std(skewed, ddof=1)) * rng.standard_normal(2000)
    f = _with_bootstrap_of_b(synthetic_fits, symmetric)
    row = {r["name"]: r for r in paper.compare_with_paper(f)}["b"]
    assert not row["determined"] and not row["boot_excludes"]
    verdict = {r["name"]: r for r in csv.DictReader(
        figures.constants_table(f, tmp_path / "c.csv").open())}["b"]["verdict"]
    assert verdict.startswith("not determined: its error")


def test_weighted_fit_refuses_bad_input():
    x = np.geomspace(0.01, 0.3, 10)
    y = rheology.mu_of_Im(x, 0.28, 0.78, 0.25)
    with pytest.raises(FitError, match="positive"):
        lsq.weighted_fit(lsq.EQ2, x, y, np.zeros_like(x))
    y[3] = np.nan
    with pytest.raises(FitError, match="non-finite"):
        lsq.weighted_fit(lsq.EQ2, x, y, np.full_like(x, 0.01))


def test_an_unconstrained_exponent_fit_is_a_fit_error_not_a_lapack_failure():
    # cn flat in Φ (as in the 5 cases of the smoke campaign with drain: both): the divergence
    # exponent runs to ~0 and Φc onto max Φ, where the effective-variance derivative of
    # log cn is not finite; that must be the fit's own FitError (recorded, the campaign goes
    # on), not numpy's LinAlgError from NaN weights (which stopped the smoke chain).
    phi = np.array([0.780, 0.785, 0.790, 0.795, 0.800, 0.805])
    cn = 50.0 * (1 + 0.01 * np.array([1, -1, 1, -1, 1, -1]))
    with pytest.raises(FitError, match="not finite"), np.errstate(divide="ignore", invalid="ignore"):
        lsq.weighted_fit(lsq.EQ6_EXPONENT, phi, np.log(cn), np.full(6, 0.05), np.full(6, 0.005))


def test_eq6_and_eq7_are_eqs2_and_3_in_the_viscous_view():
    # cn = 1/Im², ct = μ/Im² with Im from eq. (3) inverted (Sec. IV): identities, not fits.
    Im = np.geomspace(0.01, 0.5, 7)
    phi = rheology.phi_of_Im(Im, 0.8123, 0.75)
    np.testing.assert_allclose(rheology.cn_of_phi(phi, 0.75, 0.8123), 1 / Im**2, rtol=1e-10)
    mu = rheology.mu_of_Im(Im, 0.28, 0.783, 0.246)
    np.testing.assert_allclose(rheology.ct_of_phi(phi, 0.75, 0.8123, 0.28, 0.783, 0.246),
                               mu / Im**2, rtol=1e-10)
    # Eq. (1) both ways: I (1 + αv/St)^½ = (I² + αv Iv)^½.
    I, Iv = 0.02, 0.003
    St = rheology.stokes_number(I, Iv)
    assert np.isclose(rheology.visco_inertial_number(I, Iv, 2.0), I * np.sqrt(1 + 2.0 / St))


def test_a_failed_secondary_fit_is_recorded_not_silent(synthetic_campaign, monkeypatch):
    real = lsq.weighted_fit

    def failing_eq6(form, *args, **kw):
        if form.name == "eq6":
            raise FitError("eq6: forced failure for the test")
        return real(form, *args, **kw)

    monkeypatch.setattr(lsq, "weighted_fit", failing_eq6)
    f = fits.fit_campaign(synthetic_campaign, alpha_v=2.0, n_boot=0)
    assert np.isnan(float(f["cn_a"]))
    assert "forced failure" in f["cn_a"].attrs["failure_reason"]
    assert "cn_a: eq6: forced failure" in f.attrs["fit_failures"]
    # eq. (7) needs eq. (6)'s a and Φc: its failure says so.
    assert "eq6" in f["ct_mu_c"].attrs["failure_reason"]
    rows = {r["name"]: r for r in paper.compare_with_paper(f)}
    assert not rows["cn_a"]["within_tolerance"] and rows["cn_a"]["failure_reason"]
    assert np.isfinite(float(f["mu_c"]))  # the core fits are unaffected


def test_the_linear_limit_of_eq2_is_exact_on_a_line():
    # μ = μc + s Im exactly: the fit must return both to round-off, with dof n - 2.
    x = np.geomspace(1e-3, 0.2, 12)
    res = lsq.weighted_fit(lsq.EQ2_LINEAR, x, 0.27 + 1.4 * x, np.full_like(x, 0.01))
    assert np.allclose(res.values, [0.27, 1.4], rtol=0, atol=1e-12) and res.dof == 10


def test_where_mu_is_linear_in_Im_mu_c_alpha_v_and_the_slope_are_still_fitted(tmp_path):
    # b = 1e4 >> every Im of the synthetic table: eq. (2) is the line mu_c + (delta_mu/b) Im, so
    # b runs to its search bound (100). Measured on the whole case table at gap_d = 1/5
    # (2026-12-14), where this used to fail the whole fit and hold alpha_v at the paper's 2.0.
    # A concave noise pattern fits an interior b instead (seeds 0, 2-5: b = 15-50, the same
    # slope); seed 1's does not, which is the case under test.
    consts = {"mu_c": 0.27, "delta_mu": 1.5e4, "b": 1e4, "phi_c": 0.81, "a": 0.5}
    paths = syn.write_campaign(tmp_path, seed=1, alpha_v=1.0, consts=consts)
    ds = campaign.aggregate(paths)
    f = fits.fit_campaign_or_fixed_alpha(ds, n_boot=20)
    assert f["alpha_v"].attrs["status"] == "fitted"
    # 4 sigma: the same bound as test_another_alpha_v_and_other_constants_are_recovered
    for name, true in (("alpha_v", 1.0), ("mu_c", 0.27), ("phi_c", 0.81), ("a", 0.5)):
        assert abs(float(f[name]) - true) < 4 * float(f[name + "_err"]), name
    assert abs(float(f["mu_slope"]) - 1.5) < 4 * float(f["mu_slope_err"])
    assert f["mu_slope"].attrs["fitted_form"] == "eq2_linear"
    for name in ("delta_mu", "b"):
        assert np.isnan(float(f[name])) and np.isnan(float(f[name + "_err"]))
        assert "linear in Im" in f[name].attrs["failure_reason"]
        assert f"{name}_err_boot" not in f.attrs["fit_failures"]  # no error, and no false count
    figures.fig3_collapse(ds, f, tmp_path / "fig3.png")  # draws the line, not a NaN curve
    # Eq. (7) is eq. (2) over Im²: the same campaign puts it in its limit b X >> 1 (seeds 0 and 1
    # do, 2 and 3 fit an interior b of 13-34 with the same slope), with mu_c and the slope
    # delta_mu / b = 1.5 measured and delta_mu, b not apart
    assert f["ct_mu_slope"].attrs["fitted_form"] == "eq7_linear"
    assert abs(float(f["ct_mu_slope"]) - 1.5) < 4 * float(f["ct_mu_slope_err"])
    assert abs(float(f["ct_mu_c"]) - 0.27) < 4 * float(f["ct_mu_c_err"])
    for name in ("ct_delta_mu", "ct_b"):
        assert np.isnan(float(f[name])) and "b X >> 1" in f[name].attrs["failure_reason"]
    assert f["ct_exponent"].attrs["status"] == "fitted"  # on the limit's bracket
    assert abs(float(f["ct_exponent"]) - 2.0) < 4 * float(f["ct_exponent_err"])
    figures.fig4_viscosities(ds, f, tmp_path / "fig4.png")


def test_the_linear_limit_of_eq7_is_exact_on_its_curve():
    # ct = mu_c X² + s X exactly, X = a Phi/(phi_c - Phi): both to round-off, dof n - 2
    phi = np.linspace(0.6, 0.8, 12)
    X = 0.5 * phi / (0.81 - phi)
    res = lsq.weighted_fit(lsq.eq7_linear_form(0.5, 0.81), phi, 0.27 * X**2 + 1.4 * X,
                           np.full_like(phi, 0.01))
    assert np.allclose(res.values, [0.27, 1.4], rtol=0, atol=1e-10) and res.dof == 10


def test_ct_mu_slope_of_eq7_is_its_delta_mu_over_b(synthetic_fits):
    assert synthetic_fits["ct_mu_slope"].attrs["fitted_form"] == "eq7"
    ratio = float(synthetic_fits["ct_delta_mu"]) / float(synthetic_fits["ct_b"])
    assert float(synthetic_fits["ct_mu_slope"]) == pytest.approx(ratio, rel=1e-12)


def test_mu_slope_of_eq2_is_delta_mu_over_b(synthetic_fits):
    assert synthetic_fits["mu_slope"].attrs["fitted_form"] == "eq2"
    ratio = float(synthetic_fits["delta_mu"]) / float(synthetic_fits["b"])
    assert float(synthetic_fits["mu_slope"]) == pytest.approx(ratio, rel=1e-12)
    # paper's constants: 0.783 / 0.246 = 3.18
    assert abs(float(synthetic_fits["mu_slope"]) - 3.18) < 4 * float(synthetic_fits["mu_slope_err"])


def test_the_tidy_table_has_one_row_per_constant_with_its_status(synthetic_fits):
    import csv
    import io
    rows = list(csv.DictReader(io.StringIO(fits.tidy_table(synthetic_fits))))
    assert [r["constant"] for r in rows] == [n for n in paper.PAPER if n in synthetic_fits]
    mu_c = next(r for r in rows if r["constant"] == "mu_c")
    assert mu_c["status"] == "fitted" and float(mu_c["value"]) == pytest.approx(float(synthetic_fits["mu_c"]), rel=1e-5)
    assert float(mu_c["paper"]) == 0.28
    failed = list(csv.DictReader(io.StringIO(fits.tidy_table(
        xr.Dataset(attrs={"fit_error": 'too few cases, "7" needed'})))))
    assert failed == [{"constant": "all", "status": "not fitted", "value": "", "err": "",
                       "err_cov": "", "err_boot": "", "boot_lower": "", "boot_upper": "",
                       "paper": "", "paper_err": "", "reason": "too few cases, '7' needed"}]
