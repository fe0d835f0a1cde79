"""The comparison with the paper that does not depend on how I is defined.

Eqs. (2) and (3) share Im; eliminating it gives the paper's friction as a function of the
packing fraction alone,

    μ_paper(Φ) = μc + δμ / (1 + b/Im(Φ)),   Im(Φ) = (Φc − Φ)/(a Φ)     (eqs. 2, 3),

which no rescaling of I (of γ̇, of d or of the stress scale) changes. A case's distance from it
at its own Φ is therefore a difference of the model (or the set-up), never one of definitions.

The rest is measured by one factor k: the paper's laws, with the paper's constants, hold for
Im_paper = k·Im. Where such a factor sits decides what it does to αv. With I_paper = k I and
Iv_paper = kv² Iv, Im_paper² = k² I² + αv_paper kv² Iv = k² Im²(αv'), αv' = αv_paper kv²/k²:

- on d alone (I ∝ d, Iv free of d): kv = 1, so αv' = αv_paper / k²;
- on γ̇ (I ∝ γ̇, Iv ∝ γ̇): kv² = k, so αv' = αv_paper / k;
- on the stress scale (I ∝ σ^-½, Iv ∝ σ^-1): kv = k, so αv' = αv_paper.

Each placement is then a one-parameter fit (k, with αv' tied to it, exponent m in
αv' = αv_paper k^-m); having the same number of parameters, the one with the least χ² is the
one the data favour. The free fit (k and αv' both) says how far the best placement is from the
best the paper's laws can do at all.

The constants "with k" (:func:`scaled`) are the campaign's fitted constants in the paper's
definition: b·k, a/k, (δμ/b)/k (of eqs. 2 and 7), αv·k^m for the favoured placement; μc, δμ
and Φc unchanged.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.optimize import minimize

from simulator import rheology

from . import lsq
from .fitting import Cases
from .lsq import FitError
from .paper import PAPER, compare_with_paper, verdict

#: placement of the factor -> the exponent m of αv' = αv_paper k^-m (module docstring)
PLACEMENTS = {"d": 2, "gamma_dot": 1, "stress": 0}
K_RANGE = (1e-2, 1e2)  # searched on a log scale; beyond it k is not determined

#: the constants of eqs. (1)-(3), in the order the report lists them
CONSTANTS = ("alpha_v", "mu_c", "delta_mu", "b", "phi_c", "a")

#: how each constant transforms into the paper's definition: value · k^power
POWERS = {"b": 1, "a": -1, "mu_slope": -1, "cn_a": -1, "ct_b": 1, "ct_mu_slope": -1}


def _p(name: str) -> float:
    return PAPER[name][0]


def mu_of_phi_paper(phi) -> np.ndarray:
    """The paper's μ(Φ), eqs. (2) and (3) with Im eliminated (module docstring); μc at Φ ≥ Φc."""
    Im = np.clip(rheology.Im_of_phi(phi, _p("phi_c"), _p("a")), 0.0, None)
    return rheology.mu_of_Im(Im, _p("mu_c"), _p("delta_mu"), _p("b"))


def paper_residuals(cases: Cases, k: float, alpha_v: float) -> tuple[np.ndarray, np.ndarray]:
    """Weighted residuals of μ and Φ about the paper's eqs. (2), (3) at k·Im(αv), each over its
    error with that of Im by effective variance (σ² = σy² + (∂f/∂Im σIm)²)."""
    Im, sIm = cases.Im(alpha_v)
    x, sx = k * Im, k * sIm
    mu_c, dmu, b, phi_c, a = (_p(n) for n in ("mu_c", "delta_mu", "b", "phi_c", "a"))
    dmu_dx = dmu * b / (x + b) ** 2
    dphi_dx = -phi_c * a / (1.0 + a * x) ** 2
    r_mu = (cases.mu - rheology.mu_of_Im(x, mu_c, dmu, b)) / np.hypot(cases.mu_err, dmu_dx * sx)
    r_phi = (cases.phi - rheology.phi_of_Im(x, phi_c, a)) / np.hypot(cases.phi_err, dphi_dx * sx)
    return r_mu, r_phi


def paper_chi2(cases: Cases, k: float, alpha_v: float) -> float:
    r_mu, r_phi = paper_residuals(cases, k, alpha_v)
    return float(r_mu @ r_mu + r_phi @ r_phi)


def paper_rms(cases: Cases, k: float, alpha_v: float) -> tuple[float, float]:
    """Unweighted rms of μ and Φ about the paper's laws at k·Im(αv)."""
    Im, _ = cases.Im(alpha_v)
    mu = rheology.mu_of_Im(k * Im, _p("mu_c"), _p("delta_mu"), _p("b"))
    phi = rheology.phi_of_Im(k * Im, _p("phi_c"), _p("a"))
    return (float(np.sqrt(np.mean((cases.mu - mu) ** 2))),
            float(np.sqrt(np.mean((cases.phi - phi) ** 2))))


@dataclass(frozen=True)
class ScaleFit:
    """k with its Birge-scaled Δχ² profile interval, at the αv' it was fitted with."""

    k: float
    lower: float
    upper: float
    alpha_v: float
    chi2: float
    dof: int

    @property
    def err(self) -> float:
        return 0.5 * (self.upper - self.lower)


def _fit_k(cases: Cases, alpha_v_of_k, what: str, interval: bool = True) -> ScaleFit:
    """The k minimising the joint χ² of μ and Φ about the paper's laws, αv' = alpha_v_of_k(k);
    its 1σ interval only with ``interval`` (else NaN: a placement is judged by its χ² alone)."""
    if cases.n < 3:
        raise FitError(f"{what}: {cases.n} cases; need at least 3")

    def f(u):
        k = float(np.exp(u))
        return paper_chi2(cases, k, alpha_v_of_k(k))

    dof = 2 * cases.n - 1
    k, lower, upper, chi2 = lsq.log_profile_fit(
        f, tuple(np.log(K_RANGE)), dof, what, n_grid=41, xtol=1e-6, interval=interval,
        hint=": the paper's laws do not describe these cases at one scale on Im")
    return ScaleFit(k, lower, upper, float(alpha_v_of_k(k)), chi2, dof)


def fit_I_scale(cases: Cases, alpha_v: float) -> ScaleFit:
    """k at the campaign's αv: the paper's laws hold for Im_paper = k·Im(αv)."""
    return _fit_k(cases, lambda k: alpha_v, "I_scale")


def fit_placement(cases: Cases, placement: str) -> ScaleFit:
    """k with αv' tied to it as the placement of the factor says (module docstring)."""
    m = PLACEMENTS[placement]
    return _fit_k(cases, lambda k: _p("alpha_v") * k ** (-m), f"I_scale on {placement}",
                  interval=False)


def fit_free(cases: Cases, start: ScaleFit) -> tuple[float, float, float]:
    """(k, αv', χ²) of the paper's laws with both free: the best any placement could do."""
    res = minimize(lambda u: paper_chi2(cases, float(np.exp(u[0])), float(np.exp(u[1]))),
                   x0=np.log([start.k, start.alpha_v]), method="Nelder-Mead",
                   options={"xatol": 1e-6, "fatol": 1e-8, "maxiter": 4000})
    return float(np.exp(res.x[0])), float(np.exp(res.x[1])), float(res.fun)


def definition_variables(cases: Cases, alpha_v: float,
                         alpha_v_interval: tuple[float, float] | None = None):
    """The fits.nc variables of this comparison: name -> (dims, value, attrs), and the failures
    (text) of the parts that could not be done (their variables NaN with ``failure_reason``).
    ``alpha_v_interval``: the 1σ interval of a fitted αv, whose shift of k adds to its error."""
    one = {"units": "1"}
    diff = cases.mu - mu_of_phi_paper(cases.phi)
    out = {
        "mu_of_phi_paper": (("case",), mu_of_phi_paper(cases.phi), {
            **one,
            "long_name": "the paper's mu at the case's Phi, eqs. (2), (3) with Im eliminated"}),
        "mu_of_phi_rms_paper": ((), float(np.sqrt(np.mean(diff**2))), {
            **one, "long_name": "rms of mu - mu_paper(Phi) over the fitted cases: independent of "
            "the definition of I"}),
        "mu_of_phi_mean_paper": ((), float(np.mean(diff)), {
            **one, "long_name": "mean of mu - mu_paper(Phi) over the fitted cases"}),
    }
    rms_mu, rms_phi = paper_rms(cases, 1.0, alpha_v)
    out["paper_rms_mu"] = ((), rms_mu, {**one, "long_name": "rms of mu about the paper's eq. (2) "
                                        "with its constants, at Im (alpha_v fitted)"})
    out["paper_rms_phi"] = ((), rms_phi, {**one, "long_name": "rms of Phi about the paper's "
                                          "eq. (3) with its constants, at Im (alpha_v fitted)"})
    failures = []
    names = ("I_scale", "I_scale_err", "I_scale_rms_mu", "I_scale_rms_phi", "I_scale_free",
             "I_scale_free_alpha_v", "I_scale_free_chi2")
    long_names = {
        "I_scale": "k such that the paper's eqs. (2), (3) hold for Im_paper = k Im "
                   "(alpha_v fitted)",
        "I_scale_err": "1-sigma error of I_scale: Birge-scaled chi2 profile (+) its shift across "
                       "the alpha_v 1-sigma interval",
        "I_scale_rms_mu": "rms of mu about the paper's eq. (2) at I_scale Im",
        "I_scale_rms_phi": "rms of Phi about the paper's eq. (3) at I_scale Im",
        "I_scale_free": "k of the paper's laws with k and alpha_v both free",
        "I_scale_free_alpha_v": "alpha_v of the paper's laws with k and alpha_v both free",
        "I_scale_free_chi2": "joint chi2 of mu and Phi about the paper's laws, k and alpha_v free",
    }
    values = dict.fromkeys(names, np.nan)
    attrs = {n: {**one, "long_name": long_names[n]} for n in names}
    try:
        fit = fit_I_scale(cases, alpha_v)
        shift = 0.0
        if alpha_v_interval is not None:
            ends = [fit_I_scale(cases, av).k for av in alpha_v_interval]
            shift = 0.5 * abs(ends[1] - ends[0])
        values.update(I_scale=fit.k, I_scale_err=float(np.hypot(fit.err, shift)))
        values["I_scale_rms_mu"], values["I_scale_rms_phi"] = paper_rms(cases, fit.k, alpha_v)
        attrs["I_scale"].update(chi2=fit.chi2, dof=fit.dof, lower=fit.lower, upper=fit.upper)
        free = fit_free(cases, fit)
        values.update(I_scale_free=free[0], I_scale_free_alpha_v=free[1], I_scale_free_chi2=free[2])
    except FitError as err:
        failures.append(str(err))
        for n in names:
            attrs[n]["failure_reason"] = str(err)
    out |= {n: ((), values[n], attrs[n]) for n in names}

    placed = {"k": [], "chi2": [], "alpha_v": []}
    reasons = []
    for p in PLACEMENTS:
        try:
            f = fit_placement(cases, p)
            for key, v in (("k", f.k), ("chi2", f.chi2), ("alpha_v", f.alpha_v)):
                placed[key].append(v)
        except FitError as err:
            reasons.append(str(err))
            for v in placed.values():
                v.append(np.nan)
    failures += reasons
    chi2 = np.asarray(placed["chi2"])
    favoured = list(PLACEMENTS)[int(np.nanargmin(chi2))] if np.isfinite(chi2).any() else "none"
    extra = {"failure_reason": "; ".join(reasons)} if reasons else {}
    out["I_scale_placement_k"] = (("placement",), np.asarray(placed["k"]), {
        **one, **extra, "long_name": "k with alpha_v' tied to it by the placement of the factor"})
    out["I_scale_placement_chi2"] = (("placement",), chi2, {
        **one, **extra, "long_name": "joint chi2 of mu and Phi about the paper's laws for that "
        "placement (one parameter each)", "favoured_placement": favoured})
    out["I_scale_placement_alpha_v"] = (("placement",), np.asarray(placed["alpha_v"]), {
        **one, **extra, "long_name": "alpha_v' = alpha_v_paper k^-m that placement implies for "
        "this campaign's Im"})
    out["I_scale_placement_exponent"] = (
        ("placement",), np.asarray(list(PLACEMENTS.values()), float),
        {**one, "long_name": "m of alpha_v' = alpha_v_paper k^-m"})
    return out, failures


def not_compared(fits: xr.Dataset) -> str | None:
    """Why a fits Dataset holds no comparison at one scale k, or None where it holds one."""
    if fits.attrs.get("fit_error"):
        return fits.attrs["fit_error"]
    if "I_scale" not in fits:
        return "a fits.nc without it: rerun the fit rule"
    if not np.isfinite(float(fits["I_scale"])):
        return fits["I_scale"].attrs.get("failure_reason", "no finite k")
    return None


def verdicts_with_k(fits: xr.Dataset) -> dict[str, tuple[dict, dict, str, str]]:
    """Each of :data:`CONSTANTS` -> (its row raw, its row with k, the verdict raw, the verdict
    with k): :func:`simulator.analysis.paper.compare_with_paper` and ``verdict`` on the fits and
    on :func:`scaled`, the latter at the scaled αv."""
    raw = {r["name"]: r for r in compare_with_paper(fits)}
    with_k = {r["name"]: r for r in compare_with_paper(scaled(fits))}
    status = raw["alpha_v"]["status"]
    return {n: (raw[n], with_k[n], verdict(raw[n], status, raw["alpha_v"]["fitted"]),
                verdict(with_k[n], status, with_k["alpha_v"]["fitted"])) for n in CONSTANTS}


def favoured_placement(fits: xr.Dataset) -> str:
    if "I_scale_placement_chi2" not in fits:
        return "none"
    return fits["I_scale_placement_chi2"].attrs.get("favoured_placement", "none")


def scaled(fits: xr.Dataset) -> xr.Dataset:
    """The fits with each constant in the paper's definition of Im (module docstring): value,
    errors (k's error in quadrature) and bootstrap percentiles (k held: a positive factor keeps
    their order) scaled by k^power; αv by k^m of the favoured placement. A copy; NaN where k is
    not determined."""
    k, sk = float(fits["I_scale"]), float(fits["I_scale_err"])
    placement = favoured_placement(fits)
    powers = dict(POWERS)
    if placement in PLACEMENTS:
        powers["alpha_v"] = PLACEMENTS[placement]
    out = fits.copy(deep=True)
    for name, power in powers.items():
        if name not in fits:
            continue
        factor = k ** power
        value = float(fits[name])
        out[name] = out[name].copy(data=value * factor)
        for suffix in ("_err", "_err_cov", "_err_boot"):
            if name + suffix in fits:
                e = float(fits[name + suffix])
                out[name + suffix] = out[name + suffix].copy(
                    data=float(np.hypot(e * factor, abs(power) * value * factor * sk / k)))
        for suffix in ("_boot_lower", "_boot_upper"):
            if name + suffix in fits:
                out[name + suffix] = out[name + suffix].copy(
                    data=float(fits[name + suffix]) * factor)
    return out
