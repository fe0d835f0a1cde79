"""Campaign -> fits: αv, eqs. (2), (3), (6), (7) with uncertainties, and the collapse residuals.

Pipeline (:func:`fit_campaign`), on the cases that passed the homogeneity check:

1. I = γ̇ d (ρs/σn)^½, Iv = ηf γ̇/σn, St = I²/Iv from the *measured* γ̇ and σn (Sec. III).
2. αv: the value that best collapses μ and Φ, i.e. the minimum over αv of the joint weighted
   χ²(αv) = χ²_eq2(αv) + χ²_eq3(αv), each the best fit of eq. (2) resp. (3) against
   Im = I(1 + αv/St)^½ (eq. 1). Its 1σ interval is where the profile rises by
   Δχ² = max(1, χ²_min/ν) (Birge-scaled profile likelihood), and a bootstrap over cases.
3. Eqs. (2), (3) at that αv, weighted by the measured sem with the run-to-run scatter of a
   case in quadrature (measured by the campaign's replicated cases, :mod:`.scatter`) and the
   error of Im (from those of γ̇ and σn) by effective variance; uncertainties from the
   covariance (at fixed αv, plus in quadrature the constant's shift across the αv interval:
   a and b are correlated with αv) and from the bootstrap (which re-determines αv).
4. Eqs. (6), (7): cn = 1/Im², ct = μ/Im² (Sec. IV, eqs. 4–5) fitted against Φ; and the
   divergence exponent n of cn, ct ~ (Φc − Φ)^−n (paper: 2).
5. Collapse residuals: rms scatter of μ and Φ about the best fit of the forms (2), (3) against
   Im, against I alone, and against Iv alone (abscissa Iv^½, because Im → (αv Iv)^½ in the
   viscous limit and the forms' b and a absorb the factor αv^½: the comparison is fair).
6. The comparison with the paper that does not depend on the definition of I (:mod:`.definitions`):
   μ against the paper's μ(Φ), and the scale k with Im_paper = k·Im.

A fit that cannot be done raises :class:`FitError` (αv, eqs. 2 and 3) or, for the secondary
results (eqs. 6, 7, exponents, collapse on I or Iv, bootstrap), records NaN together with the
reason in the variable's ``failure_reason`` attribute and the ``fit_failures`` global attribute.
Every constant carries a ``status`` attribute: ``fitted``, ``fixed`` (αv held at a value given
by the config, or at the paper's where the data cannot fit it: ``status_reason`` says which;
no error) or ``not fitted`` (NaN, with its ``failure_reason``), so that nothing the data did not
determine can read as a result.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import xarray as xr

from simulator import rheology
from simulator.io import stamp, write_netcdf

from . import layout, lsq
from .definitions import PLACEMENTS, definition_variables
from .fitting import (BOOT_PERCENTILES, AlphaV, CoreFits, _constants, bootstrap,
                      collapse_residuals, determine_alpha_v, fit_at, mu_slope, select_cases,
                      slope_of, viscosities)
from .lsq import FitError
from .paper import LONG_NAMES, PAPER
from .scatter import Floor

FITTED, FIXED, NOT_FITTED = "fitted", "fixed", "not fitted"

# ---------------------------------------------------------------- fits.nc

def fit_campaign(campaign: xr.Dataset, alpha_v: float | None = None, n_boot: int = 200,
                 seed: int = 0, floor: Floor | None = None,
                 fixed_because: str = "fixed by the caller",
                 accept_quasi_steady: bool = False) -> xr.Dataset:
    """The whole pipeline of this module's docstring -> the fits Dataset (``fits.nc``).

    ``alpha_v=None`` determines αv from the data; a number holds it fixed (status ``fixed``,
    ``fixed_because`` its reason, no error). ``floor``: the run-to-run scatter added to each
    case's errors (None: none, the block sems alone). ``accept_quasi_steady``: fit the cases
    that are not steady but drift by less than that scatter too
    (:func:`simulator.analysis.fitting.quasi_steady`).
    Layout: one 0-d variable per constant ``name`` with ``name_err`` (the larger of the
    covariance and bootstrap errors), ``name_err_cov``, ``name_err_boot``, ``name_paper``,
    ``name_paper_err``; ``collapse_rms_{Im,I,Iv}_{mu,phi}`` and ``collapse_redchi2_...``;
    per-case ``I``, ``Iv``, ``St``, ``Im``, ``Im_err``, ``cn``, ``ct`` on the ``case`` dimension;
    the campaign's settings attributes (``<kind>_<key>``).
    """
    floor = Floor.none("no run-to-run scatter given") if floor is None else floor
    cases, excluded = select_cases(campaign, floor, accept_quasi_steady)
    if alpha_v is None:
        av = determine_alpha_v(cases)
        av_value, method = av.value, "minimum of the joint chi2 of eqs. (2), (3) over alpha_v"
    else:
        av, av_value, method = float(alpha_v), float(alpha_v), f"held fixed: {fixed_because}"
    core = fit_at(cases, av_value)
    consts = _constants(core)
    # The covariance is at fixed αv, but a and b trade off against αv (all enter via Im): add
    # the shift of each constant across the 1σ interval of αv, in quadrature.
    shift = {}
    if isinstance(av, AlphaV):
        lo, hi = _constants(fit_at(cases, av.lower)), _constants(fit_at(cases, av.upper))
        shift = {k: 0.5 * abs(hi[k] - lo[k]) for k in consts if k != "alpha_v"}
    samples, n_ok, boot_reasons = bootstrap(cases, av, n_boot, seed) if n_boot else ({}, 0, [])

    failures: list[str] = []
    ds = xr.Dataset()
    for name, value in consts.items():
        res = _result_for(core, name)
        attrs = {"units": "1", "long_name": LONG_NAMES[name], "status": FITTED}
        if name == "alpha_v" and not isinstance(av, AlphaV):
            attrs.update(status=FIXED, status_reason=fixed_because)
        if isinstance(res, FitError) or not np.isfinite(value):
            attrs.update(status=NOT_FITTED, failure_reason=str(res) if isinstance(res, FitError)
                         else "the fit returned no finite value")
            failures.append(f"{name}: {attrs['failure_reason']}")
        elif res is not None:
            attrs.update(chi2=res.chi2, dof=res.dof, notes="; ".join(res.notes))
        err_cov = float(np.hypot(_cov_error(core, name, av), shift.get(name, 0.0)))
        boot = samples.get(name, np.array([]))
        boot = boot[np.isfinite(boot)]
        if attrs["status"] != FITTED:
            # A constant the data do not determine, or one held fixed, has no error either,
            # whatever the resamples scatter by; its status says why.
            err_cov = err_boot = np.nan
        else:
            err_boot = float(np.std(boot, ddof=1)) if boot.size >= 10 else np.nan
            if n_boot and boot.size < 10:
                failures.append(f"{name}_err_boot: only {boot.size} of {n_boot} bootstrap fits "
                                f"succeeded ({'; '.join(boot_reasons) or 'no reason recorded'})")
        boot_lower, boot_upper = (np.percentile(boot, BOOT_PERCENTILES) if np.isfinite(err_boot)
                                  else (np.nan, np.nan))
        err = np.nanmax([err_cov, err_boot]) if np.isfinite([err_cov, err_boot]).any() else np.nan
        paper, paper_err, tol, kind = PAPER[name]
        attrs["tolerance"] = f"{tol} ({kind})"
        ds[name] = ((), value, attrs)
        ds[name + "_err"] = ((), err, {"units": "1", "long_name": f"uncertainty of {name}: "
                                       "max of covariance and bootstrap errors"})
        ds[name + "_err_cov"] = ((), err_cov, {"units": "1", "long_name":
                                               f"1-sigma error of {name}: fit covariance at fixed alpha_v (+) "
                                               "its shift across the alpha_v 1-sigma interval"
                                               if name != "alpha_v" else
                                               "half-width of the 1-sigma chi2 profile interval"})
        ds[name + "_err_boot"] = ((), err_boot, {"units": "1", "long_name":
                                                 f"standard deviation of {name} over the bootstrap"})
        for end, q, v in (("lower", BOOT_PERCENTILES[0], boot_lower),
                          ("upper", BOOT_PERCENTILES[1], boot_upper)):
            ds[f"{name}_boot_{end}"] = ((), float(v), {"units": "1", "long_name":
                                                       f"{q:g}th percentile of {name} over the "
                                                       "bootstrap (the central 68 %)"})
        ds[name + "_paper"] = ((), paper, {"units": "1", "long_name": f"{name} in Amarsid et al. 2017"})
        ds[name + "_paper_err"] = ((), np.nan if paper_err is None else paper_err,
                                   {"units": "1", "long_name": f"error of {name} in Amarsid et al. 2017"
                                    + (" (not given)" if paper_err is None else "")})
    slope, slope_err = mu_slope(core)
    ds["mu_slope"] = ((), slope, {"units": "1", "long_name": "delta_mu / b: the slope of eq. (2) "
                                  "at Im << b, measured even where delta_mu and b are not apart",
                                  "fitted_form": core.mu.form})
    ds["mu_slope_err"] = ((), slope_err, {"units": "1", "long_name": "1-sigma error of mu_slope "
                                          "from the fit covariance at fixed alpha_v"})
    if isinstance(core.ct, FitError):
        ct_slope, ct_slope_err, ct_form = np.nan, np.nan, "not fitted"
    else:
        (ct_slope, ct_slope_err), ct_form = slope_of(core.ct), core.ct.form
    ds["ct_mu_slope"] = ((), ct_slope, {"units": "1", "long_name": "delta_mu / b from eq. (7): "
                                        "its slope at Im << b, measured even where delta_mu and b "
                                        "are not apart", "fitted_form": ct_form})
    ds["ct_mu_slope_err"] = ((), ct_slope_err, {"units": "1", "long_name": "1-sigma error of "
                                                "ct_mu_slope from the fit covariance at fixed alpha_v"})
    if isinstance(av, AlphaV):
        ds["alpha_v_lower"] = ((), av.lower, {"units": "1", "long_name": "lower end of the 1-sigma interval of alpha_v"})
        ds["alpha_v_upper"] = ((), av.upper, {"units": "1", "long_name": "upper end of the 1-sigma interval of alpha_v"})
        ds["alpha_v_chi2_min"] = ((), av.chi2_min, {"units": "1", "long_name": "joint chi2 of eqs. (2), (3) at alpha_v"})

    for key, res in collapse_residuals(cases, av_value).items():
        label, q = key.split("_")
        attrs_rms = {"units": "1", "long_name": f"rms scatter of {q} about the best fit of eq. "
                     f"({2 if q == 'mu' else 3})'s form against {label if label != 'Iv' else 'Iv^(1/2)'}"}
        attrs_chi = {"units": "1", "long_name": f"reduced chi2 of that fit ({q} against {label})"}
        if isinstance(res, FitError):
            failures.append(f"collapse {key}: {res}")
            attrs_rms["failure_reason"] = attrs_chi["failure_reason"] = str(res)
            rms = chi = np.nan
        else:
            rms, chi = res.rms, res.chi2 / res.dof
            attrs_rms["notes"] = "; ".join(res.notes)
        ds[f"collapse_rms_{key}"] = ((), rms, attrs_rms)
        ds[f"collapse_redchi2_{key}"] = ((), chi, attrs_chi)

    Im, sIm = cases.Im(av_value)
    cn, cn_err, ct, ct_err = viscosities(cases, av_value)
    per_case = {
        "I": (cases.I, "inertial number from measured gamma_dot, sigma_n"),
        "Iv": (cases.Iv, "viscous number from measured gamma_dot, sigma_n"),
        "St": (rheology.stokes_number(cases.I, cases.Iv), "Stokes number I^2/Iv"),
        "Im": (Im, "visco-inertial number, eq. (1), at the fitted alpha_v"),
        "Im_err": (sIm, "error of Im from the sem of gamma_dot and sigma_n"),
        "cn": (cn, "effective normal viscosity 1/Im^2, eq. (5)"),
        "cn_err": (cn_err, "error of cn"), "ct": (ct, "effective shear viscosity mu/Im^2, eq. (4)"),
        "ct_err": (ct_err, "error of ct"),
    }
    ds = ds.assign_coords(case=("case", cases.case.astype(object), {"long_name": "case identifier"}))
    for name, (v, lname) in per_case.items():
        ds[name] = ("case", v, {"units": "1", "long_name": lname})
    # μ against Φ and the scale k on Im: the comparison with the paper that does not depend on
    # how I is defined (:mod:`.definitions`)
    compared, why = definition_variables(
        cases, av_value, (av.lower, av.upper) if isinstance(av, AlphaV) else None)
    failures += [f"definitions: {w}" for w in why]
    ds = ds.assign_coords(placement=("placement", np.array(list(PLACEMENTS), dtype=object),
                                     {"long_name": "where a factor k on Im would sit: d, "
                                      "gamma_dot or the stress scale"}))
    for name, (dims, v, attrs) in compared.items():
        ds[name] = (dims, v, attrs)
    ds["n_boot_ok"] = ((), n_ok, {"units": "1", "long_name": "bootstrap resamples that fitted"})
    ds.attrs.update(
        alpha_v_method=method, n_cases_fitted=cases.n, n_boot=n_boot, bootstrap_seed=seed,
        excluded_cases="; ".join(excluded), fit_failures="; ".join(failures),
        run_to_run_mu=floor.mu, run_to_run_phi=floor.phi,
        run_to_run_gamma_dot_rel=floor.gamma_dot_rel, run_to_run_sigma_n_rel=floor.sigma_n_rel,
        run_to_run_source=floor.source,
        cases_accepted="steady or quasi-steady" if accept_quasi_steady else "steady",
        error_convention="_err = max(_err_cov, _err_boot); covariance Birge-scaled by max(1, chi2/dof) "
                         "and combined with the shift across the alpha_v interval",
    )
    # The settings the cases ran with (e.g. resolution_gap_d, which alpha_v depends on: README).
    ds.attrs.update({k: v for k, v in campaign.attrs.items() if layout.is_setting(k)})
    return stamp(ds, "Fits of Amarsid et al. 2017 eqs. (1)-(3), (6), (7) to the campaign")


def _result_for(core: CoreFits, name: str):
    if name == "alpha_v":
        return None
    if core.mu.form == "eq2_linear" and name in ("delta_mu", "b"):
        slope, err = mu_slope(core)
        return FitError(f"eq2: b runs to its search bound {lsq.SCALE_RANGE[1]:g}: mu is "
                        f"linear in Im over the fitted cases (Im << b), which measures mu_c and "
                        f"the slope delta_mu / b = {slope:.3g} +- {err:.2g} (mu_slope), not "
                        "delta_mu and b apart")
    linear_ct = not isinstance(core.ct, FitError) and core.ct.form == "eq7_linear"
    if linear_ct and name in ("ct_delta_mu", "ct_b"):
        slope, err = slope_of(core.ct)
        return FitError(f"eq7: b runs to its search bound {lsq.SCALE_RANGE[1]:g}: over the "
                        "fitted cases ct follows the limit b X >> 1 of eq. (7), ct = mu_c X^2 + "
                        "(delta_mu / b) X with X = a Phi/(phi_c - Phi) at eq. (6)'s a and phi_c, "
                        f"which measures mu_c and the slope delta_mu / b = {slope:.3g} +- "
                        f"{err:.2g} (ct_mu_slope), not delta_mu and b apart")
    if name in core.mu.names:
        return core.mu
    if name in core.phi.names:
        return core.phi
    return {"cn_a": core.cn, "cn_phi_c": core.cn, "cn_exponent": core.cn_exponent,
            "ct_mu_c": core.ct, "ct_delta_mu": core.ct, "ct_b": core.ct,
            "ct_exponent": core.ct_exponent}[name]


def _cov_error(core: CoreFits, name: str, av) -> float:
    if name == "alpha_v":
        return av.err_profile if isinstance(av, AlphaV) else np.nan
    res = _result_for(core, name)
    if isinstance(res, FitError):
        return np.nan
    key = name.split("_", 1)[1] if name.startswith(("cn_", "ct_")) else name
    return float(res.errors[res.names.index(key)])


def write_fits(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write the fits Dataset atomically."""
    return write_netcdf(ds, path)


#: the columns of the tidy table of the constants (one row per constant)
TIDY_COLUMNS = ("constant", "status", "value", "err", "err_cov", "err_boot", "boot_lower",
                "boot_upper", "paper", "paper_err", "reason")


def tidy_table(fits: xr.Dataset) -> str:
    """The constants of a fits Dataset as CSV, one row per constant (``fits.csv``): its status,
    value and errors beside the paper's; the reason where it is not fitted or fixed. Without
    fits, the header and one row that gives the reason."""
    rows = [",".join(TIDY_COLUMNS)]
    if fits.attrs.get("fit_error"):
        reason = fits.attrs["fit_error"].replace('"', "'")
        return "\n".join(rows + [f'all,not fitted,,,,,,,,,"{reason}"']) + "\n"
    for name in PAPER:
        if name not in fits:
            continue
        a = fits[name].attrs
        reason = (a.get("failure_reason") or a.get("status_reason") or "").replace('"', "'")
        values = [float(fits[k]) for k in (name, f"{name}_err", f"{name}_err_cov",
                                             f"{name}_err_boot", f"{name}_boot_lower",
                                             f"{name}_boot_upper", f"{name}_paper",
                                             f"{name}_paper_err")]
        rows.append(",".join([name, a.get("status", "fitted"), *(f"{v:.6g}" for v in values),
                              f'"{reason}"']))
    return "\n".join(rows) + "\n"


def open_fits(path: str | os.PathLike) -> xr.Dataset:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def fit_campaign_or_fixed_alpha(campaign: xr.Dataset, alpha_v: float | None = None,
                                n_boot: int = 200, seed: int = 0, floor: Floor | None = None,
                                accept_quasi_steady: bool = False) -> xr.Dataset:
    """:func:`fit_campaign` with αv fitted, or fixed where the config gives it; where the data
    cannot fit αv (e.g. a campaign without viscous cases), the other constants at the paper's
    αv, with αv's status ``fixed`` and the reason it could not be fitted (never as if fitted).
    If even that fails, the returned Dataset holds only the reason (attribute ``fit_error``)."""
    common = dict(n_boot=n_boot, seed=seed, floor=floor, accept_quasi_steady=accept_quasi_steady)
    if alpha_v is not None:
        return fit_campaign(campaign, alpha_v=float(alpha_v),
                            fixed_because="fixed by the campaign config (fit.alpha_v)", **common)
    try:
        return fit_campaign(campaign, **common)
    except FitError as err:
        first = err
    paper = PAPER["alpha_v"][0]
    try:
        return fit_campaign(campaign, alpha_v=paper, **common,
                            fixed_because=f"not fitted ({first}); held at the paper's {paper:g}")
    except FitError as err:
        # Nothing can be fitted (too few or too noisy cases): record why, for the report.
        return stamp(xr.Dataset(attrs={"fit_error": f"{first}; with alpha_v = {paper:g}: {err}"}),
                     "Fits of Amarsid et al. 2017: not possible for this campaign")
