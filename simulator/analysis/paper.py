"""The paper's constants (Amarsid et al., PRE 96, 012901, 2017), the tolerances a campaign is
judged by, and the verdict of each fitted constant against them."""
from __future__ import annotations

import numpy as np
import xarray as xr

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


def compare_with_paper(fits: xr.Dataset) -> list[dict]:
    """Rows (name, fitted, err, err_cov, err_boot, boot_lower, boot_upper, paper, paper_err,
    tolerance, band_lower, band_upper, within, determined, boot_excludes, reason).

    ``status`` is the constant's (``fitted``, ``fixed``, ``not fitted``) and ``verdict`` what the
    report says of it (:func:`verdict`). ``within_tolerance`` is the nominal test of the value. ``determined`` says whether the test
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
        # an older fits.nc may lack the bootstrap percentiles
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
            # a fits.nc without statuses: what its NaN and failure reasons say
            "status": fits[name].attrs.get("status", "not fitted" if not np.isfinite(v) or
                                           fits[name].attrs.get("failure_reason") else "fitted"),
            "status_reason": fits[name].attrs.get("status_reason", ""),
        })
    return rows




def verdict(row: dict, alpha_v_status: str = "fitted", alpha_v: float = float("nan")) -> str:
    """The report's verdict on one constant (a row of :func:`compare_with_paper`): "agrees" or
    "misses the tolerance" for a fitted constant whose error is within the tolerance's
    half-width; "not determined" (or a miss, where the bootstrap's central 68 % lies wholly
    outside the band) for one whose error is wider; "not fitted" or "fixed" with the reason for
    one the data did not fit. A constant fitted while αv was held fixed is only ever "within"
    or "outside the tolerance, at αv fixed", never "agrees": part of its value is the choice."""
    if row["status"] == "fixed":
        return f"fixed at {row['fitted']:.4g}, not fitted: {row['status_reason']}"
    if row["status"] != "fitted":
        return "not fitted: " + (row["failure_reason"] or "no finite value")
    if not row["determined"]:
        undetermined = (f"its error {row['err']:.3g} exceeds the tolerance's half-width "
                        f"{row['tolerance_half_width']:.3g}")
        if row["boot_excludes"]:
            side = "above" if row["boot_lower"] > row["band_upper"] else "below"
            text = (f"misses the tolerance: {undetermined}, but the bootstrap's central 68 % "
                    f"({row['boot_lower']:.3g} to {row['boot_upper']:.3g}) lies wholly {side} "
                    f"the band [{row['band_lower']:.3g}, {row['band_upper']:.3g}]")
        else:
            text = "not determined: " + undetermined
    elif alpha_v_status == "fitted":
        text = "agrees" if row["within_tolerance"] else "misses the tolerance"
    else:
        text = "within the tolerance" if row["within_tolerance"] else "outside the tolerance"
    if alpha_v_status != "fitted" and row["name"] != "alpha_v":
        text += f" (at alpha_v fixed at {alpha_v:.4g}, not fitted)"
    return text
