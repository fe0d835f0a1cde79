"""The dimensionless numbers and constitutive laws of Amarsid et al., PRE 96, 012901 (2017),
defined once for the diagnostics, the scenes, the fits and the figures.

Notation: d mean grain diameter [m], ρs grain density [kg m-3], ηf fluid viscosity [Pa s],
γ̇ shear rate [s-1], σn = σs + σL granular normal stress [Pa]. The functions take scalars or
arrays and return the same (a NumPy float for a scalar).
"""

from __future__ import annotations

import numpy as np


def _where_loaded(sigma_n_si, value):
    """``value`` where σn > 0, NaN elsewhere (an unloaded packing has no I or Iv)."""
    s = np.asarray(sigma_n_si, dtype=float)
    return np.where(s > 0, value, np.nan)[()]


def inertial_number(gamma_dot_si, sigma_n_si, d_si, rho_s_si):
    """I = |γ̇| d (ρs/σn)^½ (Sec. III, σn for σs to account for lift); NaN where σn <= 0."""
    with np.errstate(invalid="ignore", divide="ignore"):
        value = np.abs(gamma_dot_si) * d_si * np.sqrt(rho_s_si / np.asarray(sigma_n_si, float))
    return _where_loaded(sigma_n_si, value)


def shear_rate_at_inertial_number(I, sigma_n_si, d_si, rho_s_si):
    """The shear rate at which a packing under σn has the inertial number I: γ̇ = I (σn/ρs)^½ / d."""
    return np.asarray(I) * np.sqrt(sigma_n_si / np.asarray(rho_s_si, float)) / d_si


def viscous_number(gamma_dot_si, sigma_n_si, eta_f_si):
    """Iv = ηf |γ̇| / σn (Sec. I, σn for σs); NaN where σn <= 0."""
    with np.errstate(invalid="ignore", divide="ignore"):
        value = eta_f_si * np.abs(gamma_dot_si) / np.asarray(sigma_n_si, float)
    return _where_loaded(sigma_n_si, value)


def stokes_number(I, Iv):
    """St = I²/Iv = ρs d² γ̇ / ηf (Sec. III); NaN where Iv <= 0 (the dry limit)."""
    iv = np.asarray(Iv, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = np.asarray(I, dtype=float)[()] ** 2 / iv
    return np.where(iv > 0, value, np.nan)[()]


def visco_inertial_number(I, Iv, alpha_v):
    """Im = I (1 + αv/St)^½ (eq. 1 with αi = 1), evaluated as (I² + αv Iv)^½.

    The second form is the same number (αv/St · I² = αv Iv) but stays finite when St → ∞
    (ηf → 0, dry limit) and needs no division by I.
    """
    return np.sqrt(np.asarray(I, dtype=float)[()] ** 2 + alpha_v * np.asarray(Iv))


def mu_of_Im(Im, mu_c, delta_mu, b):
    """μ(Im) = μc + δμ / (1 + b/Im)   (eq. 2), written δμ Im/(Im + b) to allow Im = 0."""
    Im = np.asarray(Im, dtype=float)
    return mu_c + delta_mu * Im / (Im + b)


def phi_of_Im(Im, phi_c, a):
    """Φ(Im) = Φc / (1 + a Im)   (eq. 3)."""
    return phi_c / (1.0 + a * np.asarray(Im, dtype=float))


def Im_of_phi(phi, phi_c, a):
    """Eq. (3) inverted: Im = (Φc − Φ)/(a Φ), the link between the frictional and viscous views."""
    phi = np.asarray(phi, dtype=float)
    return (phi_c - phi) / (a * phi)


def cn_of_phi(phi, a, phi_c, exponent=2.0):
    """Effective normal viscosity, eq. (6): cn = a² (Φ/(Φc − Φ))².

    Definition (Sec. IV, eqs. 4–5): at given Φ the granular stresses scale with the sum of the
    inertial and viscous stresses, σn = cn (σi + αv σv) ≡ cn σn Im², hence cn = 1/Im²; eq. (6)
    follows by inserting Im from eq. (3). ``exponent`` generalises the divergence,
    cn = (a Φ/(Φc − Φ))^n, to measure n (the paper: n = 2, i.e. cn ~ (Φc − Φ)^−2).
    """
    return (a * np.asarray(phi, dtype=float) / (phi_c - np.asarray(phi, dtype=float))) ** exponent


def ct_of_phi(phi, a, phi_c, mu_c, delta_mu, b, exponent=2.0):
    """Effective shear viscosity, eq. (7): ct = a² (Φ/(Φc−Φ))² {μc + δμ/(1 + a b Φ/(Φc−Φ))}.

    Definition (Sec. IV, eq. 4): σt = ct (σi + αv σv) ≡ ct σn Im², hence ct = μ/Im²; eq. (7)
    follows from eqs. (2) and (3). ``exponent`` generalises the prefactor's power as in
    :func:`cn_of_phi`.
    """
    x = a * np.asarray(phi, dtype=float) / (phi_c - np.asarray(phi, dtype=float))  # = 1/Im
    return x ** exponent * (mu_c + delta_mu / (1.0 + b * x))


def mu_from_anisotropies(a_c, a_n, a_t):
    """μ ≃ (ac + an + at)/2   (eq. 8, eq. B5): shear strength from fabric and force anisotropy."""
    return 0.5 * (np.asarray(a_c) + np.asarray(a_n) + np.asarray(a_t))
