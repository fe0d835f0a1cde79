"""Synthetic steady.nc files generated FROM the paper's equations with known constants and noise.

A campaign laid out like the paper's Fig. 2 groups: one or two control parameters vary per group,
spanning St from ~10² (inertial) to ~10⁻² (viscous) so that αv is identifiable and neither I nor
Iv alone collapses the data. μ and Φ are eqs. (2), (3) at Im(αv) (eq. 1) plus Gaussian noise of
known standard deviation, which is also written as their sem — the situation the fit assumes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from simulator import rheology
from simulator.analysis import layout

TRUE = {"alpha_v": 2.0, "mu_c": 0.280, "delta_mu": 0.783, "b": 0.246, "phi_c": 0.8123, "a": 0.750}
ETA_W = 1.0e-3  # Pa s, water
RHO_F = 1000.0  # kg m-3
D_MEAN = 2.5e-3  # m

# (group, eta_f / eta_w, gamma_dot_imposed [s-1], sigma_s [Pa], r); lists vary within a group.
GROUPS = [
    ("eta_f", np.geomspace(1, 2500, 12), 1.0, 50.0, 2.5),
    ("gamma_dot", 10.0, np.geomspace(0.28, 5.6, 10), 50.0, 2.5),
    ("gamma_dot_viscous", 1000.0, np.geomspace(0.28, 5.6, 8), 50.0, 2.5),
    ("sigma_s", 1.0, 3.0, np.linspace(20, 120, 8), 2.5),
    ("sigma_s_viscous", 500.0, 1.0, np.linspace(20, 120, 8), 2.5),
    ("r", 3.0, 2.0, 40.0, np.linspace(0.5, 3.0, 8)),
    ("eta_f+gamma_dot", np.geomspace(1, 2500, 8), np.geomspace(5.6, 0.28, 8), 80.0, 2.0),
]


def case_parameters():
    """List of (group, eta_f, gamma_dot_imposed, sigma_s, density_ratio) for all cases."""
    out = []
    for group, eta, gd, sig, r in GROUPS:
        n = max(np.size(v) for v in (eta, gd, sig, r))
        for i in range(n):
            pick = [np.atleast_1d(v)[i] if np.size(v) > 1 else float(v) for v in (eta, gd, sig, r)]
            out.append((group, pick[0] * ETA_W, pick[1], pick[2], pick[3]))
    return out


def make_case(group, eta_f, gamma_dot_imposed, sigma_s, r, rng, noise_mu, noise_phi,
              alpha_v=TRUE["alpha_v"], consts=TRUE):
    """One case's steady-state statistics as a dict name -> value (means, _std, _sem)."""
    rho_s = r * RHO_F
    # The measured shear rate and normal stress differ a little from the imposed ones (lift
    # adds σL > 0; the grains lag the fluid): the fits must use the measured values.
    gamma_dot = gamma_dot_imposed * (1 + rng.uniform(-0.05, 0.05))
    sigma_n = sigma_s * (1 + rng.uniform(0.0, 0.05))
    I = rheology.inertial_number(gamma_dot, sigma_n, D_MEAN, rho_s)
    Iv = rheology.viscous_number(gamma_dot, sigma_n, eta_f)
    Im = rheology.visco_inertial_number(I, Iv, alpha_v)
    mu = rheology.mu_of_Im(Im, consts["mu_c"], consts["delta_mu"], consts["b"]) + rng.normal(0, noise_mu)
    phi = rheology.phi_of_Im(Im, consts["phi_c"], consts["a"]) + rng.normal(0, noise_phi)
    # Anisotropies that satisfy eq. (8) up to noise; Z a function of Iv, not of Im (Fig. 6).
    a_c = 0.6 * mu
    a_t = 0.3 * mu
    a_n = 2 * mu - a_c - a_t + rng.normal(0, 0.005)
    Z = 3.5 - 0.8 * np.sqrt(Iv) + rng.normal(0, 0.02)
    mean = {
        "phi": phi, "mu": mu, "sigma_t": mu * sigma_n, "sigma_n": sigma_n, "gamma_dot": gamma_dot,
        "profile_r2": 0.99, "I": I, "Iv": Iv, "St": I**2 / Iv, "a_c": a_c, "a_n": a_n, "a_t": a_t,
        "Z": Z, "Z_no_rattlers": Z + 0.3, "sigma_fluid_xy": eta_f * gamma_dot,
    }
    sem = {"phi": noise_phi, "mu": noise_mu, "sigma_n": 0.002 * sigma_n,
           "gamma_dot": 0.002 * gamma_dot}
    out = {}
    for q, v in mean.items():
        out[q] = v
        out[q + "_sem"] = sem.get(q, 0.01 * abs(v))
        out[q + "_std"] = 10 * out[q + "_sem"]
    out.update(homogeneous=1.0, wall_time=60.0 * (1 + 10 * Iv), lbm_steps=1.0e5, dem_steps=1.0e6)
    attrs = dict(group=group, eta_f=eta_f, gamma_dot_imposed=gamma_dot_imposed, sigma_s=sigma_s,
                 density_ratio=r, rho_f=RHO_F, rho_s=rho_s, d_mean=D_MEAN)
    return out, attrs


def write_steady(path: Path, case: str, values: dict, attrs: dict, drop_units=(), bad_units=None):
    """Write one steady.nc per the layout (optionally broken, to test the error paths)."""
    units = layout.expected_units()
    ds = xr.Dataset()
    for name, v in values.items():
        a = {"units": units[name], "long_name": layout.long_name(name)}
        if name in drop_units:
            del a["units"]
        if bad_units and name in bad_units:
            a["units"] = bad_units[name]
        ds[name] = ((), float(v), a)
    ds.attrs.update(attrs, case=case, Conventions="CF-1.10")
    path.parent.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(path, engine="netcdf4")
    return path


def write_campaign(root: Path, seed=0, noise_mu=0.004, noise_phi=0.0008, params=None,
                   settings=None, **kw):
    """All synthetic cases under root/cases/<case>/steady.nc; returns the paths. ``settings``
    (``<kind>_<key>`` -> value) become attributes, as the shear cell writes them."""
    rng = np.random.default_rng(seed)
    paths = []
    for i, (group, eta_f, gd, sig, r) in enumerate(params or case_parameters()):
        values, attrs = make_case(group, eta_f, gd, sig, r, rng, noise_mu, noise_phi, **kw)
        attrs.update(settings or {})
        case = f"c{i:03d}"
        paths.append(write_steady(root / "cases" / case / "steady.nc", case, values, attrs))
    return paths
