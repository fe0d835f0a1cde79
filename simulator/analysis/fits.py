"""Campaign -> fits: αv, eqs. (2), (3), (6), (7) with uncertainties, and the collapse residuals.

Pipeline (:func:`fit_campaign`), on the cases that passed the homogeneity check:

1. I = γ̇ d (ρs/σn)^½, Iv = ηf γ̇/σn, St = I²/Iv from the *measured* γ̇ and σn (Sec. III).
2. αv: the value that best collapses μ and Φ, i.e. the minimum over αv of the joint weighted
   χ²(αv) = χ²_eq2(αv) + χ²_eq3(αv), each the best fit of eq. (2) resp. (3) against
   Im = I(1 + αv/St)^½ (eq. 1). Its 1σ interval is where the profile rises by
   Δχ² = max(1, χ²_min/ν) (Birge-scaled profile likelihood), and a bootstrap over cases.
3. Eqs. (2), (3) at that αv, weighted by the measured sem (with the measured run-to-run
   scatter of a case in quadrature, ``SEM_FLOOR``) and the
   error of Im (from the sem of γ̇ and σn) by effective variance; uncertainties from the
   covariance (at fixed αv, plus in quadrature the constant's shift across the αv interval:
   a and b are correlated with αv) and from the bootstrap (which re-determines αv).
4. Eqs. (6), (7): cn = 1/Im², ct = μ/Im² (Sec. IV, eqs. 4–5) fitted against Φ; and the
   divergence exponent n of cn, ct ~ (Φc − Φ)^−n (paper: 2).
5. Collapse residuals: rms scatter of μ and Φ about the best fit of the forms (2), (3) against
   Im, against I alone, and against Iv alone (abscissa Iv^½, because Im → (αv Iv)^½ in the
   viscous limit and the forms' b and a absorb the factor αv^½: the comparison is fair).

A fit that cannot be done raises :class:`FitError` (αv, eqs. 2 and 3) or, for the secondary
results (eqs. 6, 7, exponents, collapse on I or Iv, bootstrap), records NaN together with the
reason in the variable's ``failure_reason`` attribute and the ``fit_failures`` global attribute.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import xarray as xr
from scipy.optimize import brentq, minimize_scalar

from . import lsq, rheology
from simulator.io import stamp, write_netcdf
from .lsq import FitError

#: Floors added in quadrature to the measured sem: the run-to-run scatter of one case. The block
#: sem of a case's time series measures only how well its time average is known; independent
#: packings of the same case scatter more (convergence study, 2026-12-13: five seeds of water at
#: 0.56 s-1, 20 Pa, d/dx = 8 gave std 0.011 in μ and 0.0048 in Φ, 4x the block sem, which also
#: grows by up to 2x when fewer, longer blocks are used on the viscous cases' series: the series
#: decorrelate over about a strain). With the sem alone a few long, quiet cases would carry the
#: fit. Both floors are far below the acceptance tolerances (μc ± 0.03, Φc ± 0.01).
SEM_FLOOR = {"mu": 0.011, "phi": 0.0048}
#: Relative floor for the errors of cn and ct (same reason; 1 % ≪ their decades of range).
VISCOSITY_REL_FLOOR = 1e-2

#: Percentiles of the bootstrap reported beside its std: the central 68 %, the 1σ points of a
#: normal distribution. A skewed bootstrap has a std set by its long tail while its percentiles
#: still bound the other side: eq. (2) on the start-eq3 campaign of 0.6.3 gave b a std of 0.72
#: but a 68 % interval of 0.39-1.41 (its resamples slide along δμ/b ≈ const towards the linear
#: limit), which lies wholly above the paper's tolerance.
BOOT_PERCENTILES = (15.87, 84.13)

#: The paper's values: name -> (value, error or None, acceptance tolerance, tolerance kind).
#: Tolerances are those of the campaign issue: μc ± 0.03, Φc ± 0.01, a, b, δμ within ± 30 %,
#: αv within [1, 4]. Eqs. (6), (7) use the constants of eqs. (2), (3) (Sec. IV), so the cn, ct
#: constants' paper values are those; the divergence exponent is 2 (Sec. IV).
PAPER = {
    "alpha_v": (2.0, None, (1.0, 4.0), "interval"),
    "mu_c": (0.280, 0.002, 0.03, "absolute"),
    "delta_mu": (0.783, 0.014, 0.30, "relative"),
    "b": (0.246, 0.008, 0.30, "relative"),
    "phi_c": (0.8123, 0.0003, 0.01, "absolute"),
    "a": (0.750, 0.003, 0.30, "relative"),
    "cn_a": (0.750, 0.003, 0.30, "relative"),
    "cn_phi_c": (0.8123, 0.0003, 0.01, "absolute"),
    "cn_exponent": (2.0, None, 0.30, "relative"),
    "ct_mu_c": (0.280, 0.002, 0.03, "absolute"),
    "ct_delta_mu": (0.783, 0.014, 0.30, "relative"),
    "ct_b": (0.246, 0.008, 0.30, "relative"),
    "ct_exponent": (2.0, None, 0.30, "relative"),
}

LONG_NAMES = {
    "alpha_v": "viscous coefficient of the visco-inertial number Im, eq. (1)",
    "mu_c": "quasistatic bulk friction coefficient, eq. (2)",
    "delta_mu": "friction increment, eq. (2)",
    "b": "visco-inertial number scale of the friction law, eq. (2)",
    "phi_c": "critical packing fraction, eq. (3)",
    "a": "dilatancy coefficient, eq. (3)",
    "cn_a": "a from the effective normal viscosity cn(phi), eq. (6)",
    "cn_phi_c": "phi_c from the effective normal viscosity cn(phi), eq. (6)",
    "cn_exponent": "divergence exponent n of cn ~ (phi_c - phi)^-n (paper: 2)",
    "ct_mu_c": "mu_c from the effective shear viscosity ct(phi), eq. (7)",
    "ct_delta_mu": "delta_mu from the effective shear viscosity ct(phi), eq. (7)",
    "ct_b": "b from the effective shear viscosity ct(phi), eq. (7)",
    "ct_exponent": "divergence exponent n of ct ~ (phi_c - phi)^-n (paper: 2)",
}

ALPHA_V_RANGE = (1e-2, 1e2)  # searched on a log scale; beyond it αv is not determined


@dataclass(frozen=True)
class Cases:
    """The per-case arrays the fits use (one entry per selected case)."""

    case: np.ndarray
    I: np.ndarray
    Iv: np.ndarray
    rel_err_gamma_dot: np.ndarray  # sem/mean of the measured shear rate
    rel_err_sigma_n: np.ndarray
    mu: np.ndarray
    mu_err: np.ndarray  # sem with SEM_FLOOR in quadrature
    phi: np.ndarray
    phi_err: np.ndarray

    @property
    def n(self) -> int:
        return self.case.size

    def take(self, idx) -> "Cases":
        return replace(self, **{k: getattr(self, k)[idx] for k in self.__dataclass_fields__})

    def Im(self, alpha_v: float) -> tuple[np.ndarray, np.ndarray]:
        """Im (eq. 1) and its error from the sem of γ̇ and σn.

        Im² = I² + αv Iv with I² ∝ γ̇²/σn and Iv ∝ γ̇/σn, so
        δIm/Im = ½ [((2I² + αv Iv)/Im²)² (δγ̇/γ̇)² + (δσn/σn)²]^½.
        """
        Im = rheology.visco_inertial_number(self.I, self.Iv, alpha_v)
        k = (2 * self.I**2 + alpha_v * self.Iv) / Im**2
        return Im, 0.5 * Im * np.hypot(k * self.rel_err_gamma_dot, self.rel_err_sigma_n)


def select_cases(campaign: xr.Dataset, sem_floor=SEM_FLOOR) -> tuple[Cases, list[str]]:
    """The cases to fit, and the reasons others were left out.

    Excluded: cases flagged ``steady == 0`` (no steady window within the case's ``max_strain``:
    a viscous packing still dilating, its skeleton loaded by the pore suction, is a transient,
    not a point of the steady rheology), cases flagged ``homogeneous == 0`` (the paper's
    averages assume a homogeneous shear band in the control volume) and cases with non-finite
    or non-positive γ̇, σn, Φ, μ.
    """
    n = campaign.sizes.get("case", 0)
    keep = np.ones(n, dtype=bool)
    excluded: list[str] = []
    ids = campaign["case"].values.astype(str) if n else np.array([], dtype=str)
    for flag, reason in (("steady", "not steady"), ("homogeneous", "not homogeneous")):
        if flag in campaign:
            bad = keep & (campaign[flag].values == 0)
            excluded += [f"{c}: {reason}" for c in ids[bad]]
            keep &= ~bad
    for name in ("gamma_dot", "sigma_n", "phi", "mu", "eta_f", "rho_s", "d_mean"):
        v = campaign[name].values
        bad = keep & ~(np.isfinite(v) & (v > 0) if name != "eta_f" else np.isfinite(v) & (v >= 0))
        excluded += [f"{c}: {name} = {x}" for c, x in zip(ids[bad], v[bad])]
        keep &= ~bad
    c = campaign.isel(case=np.flatnonzero(keep))

    def sem(name):
        return np.nan_to_num(c[name + "_sem"].values, nan=0.0)

    g, s = c["gamma_dot"].values, c["sigma_n"].values
    I = rheology.inertial_number(g, s, c["d_mean"].values, c["rho_s"].values)
    Iv = rheology.viscous_number(g, s, c["eta_f"].values)
    cases = Cases(
        case=c["case"].values.astype(str), I=I, Iv=Iv,
        rel_err_gamma_dot=sem("gamma_dot") / g, rel_err_sigma_n=sem("sigma_n") / s,
        mu=c["mu"].values, mu_err=np.hypot(sem("mu"), sem_floor["mu"]),
        phi=c["phi"].values, phi_err=np.hypot(sem("phi"), sem_floor["phi"]),
    )
    return cases, excluded


# ---------------------------------------------------------------- αv, eqs. (1)-(3)

def joint_chi2(cases: Cases, alpha_v: float) -> float:
    """χ²_eq2 + χ²_eq3 of the best fits against Im(αv): the collapse objective for αv."""
    Im, sIm = cases.Im(alpha_v)
    return (lsq.best_chi2(lsq.EQ2, Im, cases.mu, cases.mu_err, sIm)
            + lsq.best_chi2(lsq.EQ3, Im, cases.phi, cases.phi_err, sIm))


@dataclass(frozen=True)
class AlphaV:
    value: float
    lower: float  # 1σ profile interval
    upper: float
    chi2_min: float
    dof: int

    @property
    def err_profile(self) -> float:
        return 0.5 * (self.upper - self.lower)


def determine_alpha_v(cases: Cases, bracket=None, n_grid=25) -> AlphaV:
    """αv minimising :func:`joint_chi2`, with its Birge-scaled Δχ² profile interval.

    ``bracket`` (lo, hi) skips the coarse grid (the bootstrap searches near the full-data
    value). Raises :class:`FitError` if the minimum or an end of the interval lies outside
    ``ALPHA_V_RANGE``: then the cases do not constrain αv (they need St ~ αv, i.e. both
    inertia- and viscosity-dominated flows).
    """
    if cases.n < 7:  # 5 law parameters + αv, and ν ≥ 1 for each fit
        raise FitError(f"alpha_v: {cases.n} cases; need at least 7 to determine it")

    def f(u):
        return joint_chi2(cases, float(np.exp(u)))

    lo, hi = np.log(ALPHA_V_RANGE)
    if bracket is None:
        grid = np.linspace(lo, hi, n_grid)
        chi = np.array([f(u) for u in grid])
        k = int(np.argmin(chi))
        if k in (0, n_grid - 1):
            raise FitError(
                f"alpha_v: best collapse at the end {np.exp(grid[k]):.3g} of the range "
                f"{ALPHA_V_RANGE}; the data do not constrain alpha_v (need cases with St ~ alpha_v)"
            )
        a, b = grid[k - 1], grid[k + 1]
    else:
        a, b = np.log(bracket)
    res = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": 1e-4})
    u0, chi0 = float(res.x), float(res.fun)
    dof = 2 * cases.n - 6
    target = chi0 + max(1.0, chi0 / dof)

    def crossing(end):
        if f(end) < target:
            raise FitError(
                f"alpha_v: the collapse objective does not rise by Δχ² within {ALPHA_V_RANGE}; "
                "alpha_v is not bounded by the data on that side"
            )
        return float(np.exp(brentq(lambda u: f(u) - target, *sorted((u0, end)), xtol=1e-4)))

    return AlphaV(float(np.exp(u0)), crossing(lo), crossing(hi), chi0, dof)


@dataclass(frozen=True)
class CoreFits:
    alpha_v: float
    mu: lsq.FitResult  # eq. (2), or its limit Im << b (form "eq2_linear": see fit_mu)
    phi: lsq.FitResult
    cn: lsq.FitResult | FitError
    cn_exponent: lsq.FitResult | FitError
    ct: lsq.FitResult | FitError
    ct_exponent: lsq.FitResult | FitError


def viscosities(cases: Cases, alpha_v: float):
    """cn = 1/Im², ct = μ/Im² (Sec. IV, eqs. 4–5) and their errors (sem of γ̇, σn, μ; floor)."""
    Im, sIm = cases.Im(alpha_v)
    rel_cn = np.hypot(2 * sIm / Im, VISCOSITY_REL_FLOOR)
    rel_ct = np.hypot(rel_cn, cases.mu_err / cases.mu)
    cn, ct = 1.0 / Im**2, cases.mu / Im**2
    return cn, rel_cn * cn, ct, rel_ct * ct


def _try(fn, *args, **kw):
    try:
        return fn(*args, **kw)
    except FitError as exc:
        return exc


def fit_mu(Im, sIm, cases: Cases) -> lsq.FitResult:
    """Eq. (2), or its limit μ = μc + (δμ/b) Im where b runs to its upper search bound.

    That happens when every fitted case has Im ≪ b: μ is then linear in Im, which measures μc
    and the slope δμ/b but not δμ and b apart (measured: the whole case table at gap_d = 1/5,
    2026-12-14). Raising there would lose μc, αv and eq. (3) with it; any other failure of
    eq. (2) still raises.
    """
    free = lsq.weighted_fit(lsq.EQ2, Im, cases.mu, cases.mu_err, sIm, strict=False)
    if not free.notes:  # what the strict fit returns
        return free
    if free.as_dict()["b"] >= lsq.EQ2.theta_range(Im)[2]:
        return lsq.weighted_fit(lsq.EQ2_LINEAR, Im, cases.mu, cases.mu_err, sIm)
    return lsq.weighted_fit(lsq.EQ2, Im, cases.mu, cases.mu_err, sIm)  # raises, with the reason


def mu_slope(core: CoreFits) -> tuple[float, float]:
    """δμ/b (the slope of eq. 2 at Im ≪ b) and its covariance error."""
    fit = core.mu
    if fit.form == "eq2_linear":
        return float(fit.values[1]), float(fit.errors[1])
    d, b = fit.values[1], fit.values[2]
    var = (fit.cov[1, 1] / b**2 + d**2 * fit.cov[2, 2] / b**4 - 2 * d * fit.cov[1, 2] / b**3)
    return float(d / b), float(np.sqrt(max(var, 0.0)))


def fit_at(cases: Cases, alpha_v: float) -> CoreFits:
    """Eqs. (2), (3) against Im(αv), then eqs. (6), (7) and the exponents against Φ."""
    Im, sIm = cases.Im(alpha_v)
    mu = fit_mu(Im, sIm, cases)
    phi = lsq.weighted_fit(lsq.EQ3, Im, cases.phi, cases.phi_err, sIm)
    cn, cn_err, ct, ct_err = viscosities(cases, alpha_v)
    p, sp = cases.phi, cases.phi_err
    cn_fit = _try(lsq.weighted_fit, lsq.EQ6, p, cn, cn_err, sp)
    cn_exp = _try(lsq.weighted_fit, lsq.EQ6_EXPONENT, p, np.log(cn), cn_err / cn, sp)
    if isinstance(cn_fit, FitError):
        ct_fit = ct_exp = FitError(f"eq7: needs a, phi_c from eq6, which failed ({cn_fit})")
    else:
        a, phi_c = cn_fit.values
        ct_fit = _try(lsq.weighted_fit, lsq.eq7_form(a, phi_c), p, ct, ct_err, sp)
        if isinstance(ct_fit, FitError):
            ct_exp = FitError(f"eq7_exponent: needs the eq7 fit, which failed ({ct_fit})")
        else:
            ct_exp = _try(lsq.weighted_fit, lsq.eq7_exponent_form(*ct_fit.values, a),
                          p, np.log(ct), ct_err / ct, sp)
    return CoreFits(alpha_v, mu, phi, cn_fit, cn_exp, ct_fit, ct_exp)


# ---------------------------------------------------------------- collapse residuals

def collapse_residuals(cases: Cases, alpha_v: float) -> dict[str, lsq.FitResult | FitError]:
    """Best fits of the forms (2), (3) against Im, I alone and Iv^½ alone (see module doc).

    Keys ``"{Im,I,Iv}_{mu,phi}"``; each result's ``rms`` is the scatter of the collapse.
    """
    Im, sIm = cases.Im(alpha_v)
    sqrt_Iv = np.sqrt(cases.Iv)
    # δ(Iv^½)/Iv^½ = ½ [(δγ̇/γ̇)² + (δσn/σn)²]^½ ; δI/I = [(δγ̇/γ̇)² + (½ δσn/σn)²]^½
    s_sqrt_Iv = 0.5 * sqrt_Iv * np.hypot(cases.rel_err_gamma_dot, cases.rel_err_sigma_n)
    sI = cases.I * np.hypot(cases.rel_err_gamma_dot, 0.5 * cases.rel_err_sigma_n)
    out = {}
    for label, x, sx in (("Im", Im, sIm), ("I", cases.I, sI), ("Iv", sqrt_Iv, s_sqrt_Iv)):
        out[f"{label}_mu"] = _try(lsq.weighted_fit, lsq.EQ2, x, cases.mu, cases.mu_err, sx,
                                  strict=False)
        out[f"{label}_phi"] = _try(lsq.weighted_fit, lsq.EQ3, x, cases.phi, cases.phi_err, sx,
                                   strict=False)
    return out


# ---------------------------------------------------------------- bootstrap

def _constants(core: CoreFits) -> dict[str, float]:
    mu = core.mu.as_dict()
    if core.mu.form == "eq2_linear":  # δμ and b are not determined apart (fit_mu)
        mu = {"mu_c": mu["mu_c"], "delta_mu": np.nan, "b": np.nan}
    out = {"alpha_v": core.alpha_v, **mu, **core.phi.as_dict()}
    for prefix, res, keep in (("cn_", core.cn, ("a", "phi_c")), ("cn_", core.cn_exponent, ("exponent",)),
                              ("ct_", core.ct, ("mu_c", "delta_mu", "b")),
                              ("ct_", core.ct_exponent, ("exponent",))):
        for k in keep:
            out[prefix + k] = np.nan if isinstance(res, FitError) else res.as_dict()[k]
    return out


def bootstrap(cases: Cases, alpha_v: AlphaV | float, n_boot: int, seed: int):
    """Resample cases with replacement and redo the fits (αv re-determined if it was fitted).

    Returns (samples: name -> array of successful values, n_ok, first failure reasons).
    """
    rng = np.random.default_rng(seed)
    samples: dict[str, list[float]] = {}
    reasons: list[str] = []
    n_ok = 0
    for _ in range(n_boot):
        sub = cases.take(rng.integers(0, cases.n, cases.n))
        try:
            if isinstance(alpha_v, AlphaV):
                bracket = (max(alpha_v.value / 10, ALPHA_V_RANGE[0]),
                           min(alpha_v.value * 10, ALPHA_V_RANGE[1]))
                res = minimize_scalar(lambda u: joint_chi2(sub, float(np.exp(u))),
                                      bounds=np.log(bracket), method="bounded",
                                      options={"xatol": 1e-3})
                av = float(np.exp(res.x))
            else:
                av = float(alpha_v)
            consts = _constants(fit_at(sub, av))
        except FitError as exc:
            if len(reasons) < 3:
                reasons.append(str(exc))
            continue
        n_ok += 1
        for k, v in consts.items():
            samples.setdefault(k, []).append(v)
    return {k: np.asarray(v) for k, v in samples.items()}, n_ok, reasons


# ---------------------------------------------------------------- fits.nc

def fit_campaign(campaign: xr.Dataset, alpha_v: float | None = None, n_boot: int = 200,
                 seed: int = 0, sem_floor=SEM_FLOOR) -> xr.Dataset:
    """The whole pipeline of this module's docstring -> the fits Dataset (``fits.nc``).

    ``alpha_v=None`` determines αv from the data; a number holds it fixed (recorded in the
    ``alpha_v_method`` attribute), e.g. for a campaign that cannot constrain it.
    Layout: one 0-d variable per constant ``name`` with ``name_err`` (the larger of the
    covariance and bootstrap errors), ``name_err_cov``, ``name_err_boot``, ``name_paper``,
    ``name_paper_err``; ``collapse_rms_{Im,I,Iv}_{mu,phi}`` and ``collapse_redchi2_...``;
    per-case ``I``, ``Iv``, ``St``, ``Im``, ``Im_err``, ``cn``, ``ct`` on the ``case`` dimension;
    the campaign's ``numerics_*`` attributes.
    """
    cases, excluded = select_cases(campaign, sem_floor)
    if alpha_v is None:
        av = determine_alpha_v(cases)
        av_value, method = av.value, "minimum of the joint chi2 of eqs. (2), (3) over alpha_v"
    else:
        av, av_value, method = float(alpha_v), float(alpha_v), "held fixed by the caller"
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
        attrs = {"units": "1", "long_name": LONG_NAMES[name]}
        if isinstance(res, FitError):
            attrs["failure_reason"] = str(res)
            failures.append(f"{name}: {res}")
        elif res is not None:
            attrs.update(chi2=res.chi2, dof=res.dof, notes="; ".join(res.notes))
        err_cov = float(np.hypot(_cov_error(core, name, av), shift.get(name, 0.0)))
        boot = samples.get(name, np.array([]))
        boot = boot[np.isfinite(boot)]
        if isinstance(res, FitError):
            # A constant the full data do not determine has no error either, whatever the
            # resamples that did fit it scatter by; its failure_reason already says why.
            err_boot = np.nan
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
    ds["n_boot_ok"] = ((), n_ok, {"units": "1", "long_name": "bootstrap resamples that fitted"})
    ds.attrs.update(
        alpha_v_method=method, n_cases_fitted=cases.n, n_boot=n_boot, bootstrap_seed=seed,
        excluded_cases="; ".join(excluded), fit_failures="; ".join(failures),
        sem_floor_mu=sem_floor["mu"], sem_floor_phi=sem_floor["phi"],
        viscosity_rel_floor=VISCOSITY_REL_FLOOR,
        error_convention="_err = max(_err_cov, _err_boot); covariance Birge-scaled by max(1, chi2/dof) "
                         "and combined with the shift across the alpha_v interval",
    )
    # The numerics the cases ran with (e.g. gap_d, which alpha_v depends on: README).
    ds.attrs.update({k: v for k, v in campaign.attrs.items() if k.startswith("numerics_")})
    return stamp(ds, "Fits of Amarsid et al. 2017 eqs. (1)-(3), (6), (7) to the campaign")


def _result_for(core: CoreFits, name: str):
    if name == "alpha_v":
        return None
    if core.mu.form == "eq2_linear" and name in ("delta_mu", "b"):
        slope, err = mu_slope(core)
        return FitError(f"eq2: b runs to its search bound {lsq.EQ2.theta_range(None)[2]:g}: mu is "
                        f"linear in Im over the fitted cases (Im << b), which measures mu_c and "
                        f"the slope delta_mu / b = {slope:.3g} +- {err:.2g} (mu_slope), not "
                        "delta_mu and b apart")
    if name in core.mu.names:
        return core.mu
    if name in core.phi.names:
        return core.phi
    return {"cn_a": core.cn, "cn_phi_c": core.cn, "cn_exponent": core.cn_exponent,
            "ct_mu_c": core.ct, "ct_delta_mu": core.ct, "ct_b": core.ct,
            "ct_exponent": core.ct_exponent}[name]


def _cov_error(core: CoreFits, name: str, av) -> float:
    if name == "alpha_v":
        return av.err_profile if isinstance(av, AlphaV) else 0.0
    res = _result_for(core, name)
    if isinstance(res, FitError):
        return np.nan
    key = name.split("_", 1)[1] if name.startswith(("cn_", "ct_")) else name
    return float(res.errors[res.names.index(key)])


def write_fits(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write the fits Dataset atomically."""
    return write_netcdf(ds, path)


def compare_with_paper(fits: xr.Dataset) -> list[dict]:
    """Rows (name, fitted, err, err_cov, err_boot, boot_lower, boot_upper, paper, paper_err,
    tolerance, band_lower, band_upper, within, determined, boot_excludes, reason).

    ``within_tolerance`` is the nominal test of the value. ``determined`` says whether the test
    means anything: it is False where the constant's error is wider than the tolerance's
    half-width (e.g. delta_mu = 0.68 +- 2.3 against 0.783 +- 30 %, where Im << b leaves only
    delta_mu / b measured), so that an undetermined value is neither passed nor failed.
    ``boot_excludes`` is True where the bootstrap's central 68 % lies wholly outside the
    tolerance band: a constant with a long-tailed bootstrap can be undetermined and still be
    known to miss."""
    rows = []
    for name, (paper, paper_err, tol, kind) in PAPER.items():
        if name not in fits:
            continue
        v = float(fits[name])
        if kind == "interval":
            band = tol
            tol_text = f"[{tol[0]}, {tol[1]}]"
        elif kind == "absolute":
            band = (paper - tol, paper + tol)
            tol_text = f"± {tol}"
        else:
            band = (paper - tol * abs(paper), paper + tol * abs(paper))
            tol_text = f"± {100 * tol:.0f} %"
        within = band[0] <= v <= band[1]
        half_width = (band[1] - band[0]) / 2
        # fits written before 0.7.0 have no bootstrap percentiles
        lower, upper = (float(fits[f"{name}_boot_{end}"]) if f"{name}_boot_{end}" in fits else np.nan
                        for end in ("lower", "upper"))
        err = float(fits[name + "_err"])
        rows.append({
            "name": name, "fitted": v, "err": err,
            "err_cov": float(fits[name + "_err_cov"]), "err_boot": float(fits[name + "_err_boot"]),
            "boot_lower": lower, "boot_upper": upper,
            "paper": paper, "paper_err": np.nan if paper_err is None else paper_err,
            "tolerance": tol_text, "band_lower": float(band[0]), "band_upper": float(band[1]),
            "within_tolerance": bool(within) if np.isfinite(v) else False,
            # a NaN error (no covariance, no bootstrap) leaves the nominal test standing
            "determined": not (np.isfinite(v) and err > half_width),
            "boot_excludes": bool(lower > band[1] or upper < band[0]),  # False where NaN
            "tolerance_half_width": half_width,
            "failure_reason": fits[name].attrs.get("failure_reason", ""),
        })
    return rows


def open_fits(path: str | os.PathLike) -> xr.Dataset:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def fit_campaign_or_fixed_alpha(campaign: xr.Dataset, alpha_v: float | None = None,
                                n_boot: int = 200, seed: int = 0) -> xr.Dataset:
    """:func:`fit_campaign`, falling back to the paper's alpha_v = 2 when the data cannot
    constrain alpha_v (e.g. a campaign without viscous cases); the reason is recorded in the
    ``alpha_v_fallback`` attribute so the report can say why alpha_v was not fitted. If even
    that fails, the returned Dataset holds only the reason (attribute ``fit_error``)."""
    if alpha_v is not None:
        return fit_campaign(campaign, alpha_v=float(alpha_v), n_boot=n_boot, seed=seed)
    try:
        return fit_campaign(campaign, n_boot=n_boot, seed=seed)
    except FitError as err:
        first = err
    try:
        fits = fit_campaign(campaign, alpha_v=PAPER["alpha_v"][0], n_boot=n_boot, seed=seed)
    except FitError as err:
        # Nothing can be fitted (too few or too noisy cases): record why, for the report.
        return stamp(xr.Dataset(attrs={"fit_error": f"{first}; with alpha_v = 2: {err}"}),
                     "Fits of Amarsid et al. 2017: not possible for this campaign")
    fits.attrs["alpha_v_fallback"] = f"alpha_v held at the paper's value: {first}"
    return fits
