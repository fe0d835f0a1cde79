"""Fabric and force anisotropies (paper, Appendix B, eq. B4) and coordination numbers.

With theta the orientation of the contact normal, folded into [0, pi):
    P(theta)      = (1/pi) [1 + a_c cos 2(theta - theta_c)]
    <f_n>(theta)  = f0 [1 + a_n cos 2(theta - theta_n)]                           (B4)
    <f_t>(theta)  = -f0 a_t sin 2(theta - theta_t)
The fits are the lowest-order Fourier fits: a_c from the exact Fourier coefficients of the
empirical distribution, a_c = 2 |<exp(2 i theta)>|; <f_n> and <f_t> by linear least squares of the
contact forces on (1, cos 2 theta, sin 2 theta), which estimates the conditional means without
binning. f0 is the mean normal force over the contacts, as the paper defines it ("f0 is the mean
force"; Azema & Radjai use the same), not the fitted intercept c0 of <f_n>(theta): with both
directions aligned c0 = f0 / (1 + a_c a_n / 2), so the intercept would inflate a_n and a_t by
that cross term (7 % at I ~ 0.1 in dry shear). Amplitudes are returned >= 0 with their
directions; then (B5)
    mu ~ (a_c + a_n + a_t) / 2      (directions nearly coinciding, cross products neglected).
f_t is the tangential force, along t = (-n_y, n_x), that i exerts on j (n from i to j), the sign
in which it enters sigma = f (x) l; so theta_t, like theta_n, is the direction of the major
principal stress its part contributes. Swapping i and j leaves f_n, f_t and theta (mod pi)
unchanged, so each contact enters once.
"""
from __future__ import annotations

import numpy as np

from simulator.dem.contacts import ContactSet
from simulator.dem.particles import FREE, Particles
from simulator.diagnostics.packing import ControlVolume


def contacts_in_volume(c: ContactSet, p: Particles, cv: ControlVolume) -> np.ndarray:
    """Mask of contacts whose contact point lies in the control volume."""
    yc = p.pos[c.i, 1] + (p.radius[c.i] - 0.5 * c.overlap) * c.normal[:, 1]
    return cv.contains(yc)


def anisotropies(theta: np.ndarray, fn: np.ndarray, ft: np.ndarray) -> dict:
    """a_c, a_n, a_t, theta_c, theta_n, theta_t [rad], f0 from contact orientations and forces.

    theta in [0, pi); fn, ft the normal and tangential forces in the convention of the module."""
    nan = float("nan")
    if theta.size < 4:
        return dict(a_c=nan, a_n=nan, a_t=nan, theta_c=nan, theta_n=nan, theta_t=nan, f0=nan)
    c2 = np.cos(2 * theta)
    s2 = np.sin(2 * theta)
    C, S = c2.mean(), s2.mean()
    a_c = 2 * np.hypot(C, S)
    theta_c = 0.5 * np.arctan2(S, C)
    basis = np.stack([np.ones_like(c2), c2, s2], axis=1)
    _, a1, a2 = np.linalg.lstsq(basis, fn, rcond=None)[0]
    b1, b2 = np.linalg.lstsq(basis[:, 1:], ft, rcond=None)[0]
    f0 = fn.mean()
    # -f0 a_t sin 2(th - th_t) = f0 a_t sin 2th_t cos 2th - f0 a_t cos 2th_t sin 2th
    return dict(a_c=float(a_c), theta_c=float(theta_c % np.pi),
                a_n=float(np.hypot(a1, a2) / f0), theta_n=float(0.5 * np.arctan2(a2, a1) % np.pi),
                a_t=float(np.hypot(b1, b2) / f0), theta_t=float(0.5 * np.arctan2(b1, -b2) % np.pi),
                f0=float(f0))


def contact_anisotropies(c: ContactSet, mask: np.ndarray) -> dict:
    theta = np.arctan2(c.normal[mask, 1], c.normal[mask, 0]) % np.pi
    # ContactSet.ft acts on i; the force on j, the one in sigma = f (x) l, is -ft
    return anisotropies(theta, c.fn[mask], -c.ft[mask])


def coordination(c: ContactSet, p: Particles, cv: ControlVolume) -> tuple[float, float, float]:
    """(Z, Z without rattlers, rattler fraction) of the free grains centred in the volume.

    Rattlers are free grains with fewer than 2 contacts, removed iteratively (removing one can
    leave a neighbour with fewer than 2); glued grains are never rattlers."""
    n = p.n
    active = np.ones(n, bool)
    keep = np.ones(c.n, bool)
    while True:
        z = np.bincount(c.i[keep], minlength=n) + np.bincount(c.j[keep], minlength=n)
        rattle = active & (p.kind == FREE) & (z < 2)
        if not rattle.any():
            break
        active &= ~rattle
        keep &= active[c.i] & active[c.j]
    z_all = np.bincount(c.i, minlength=n) + np.bincount(c.j, minlength=n)
    inside = cv.contains(p.pos[:, 1]) & (p.kind == FREE)
    n_in = inside.sum()
    if n_in == 0:
        return float("nan"), float("nan"), float("nan")
    core = inside & active
    zr = float(z[core].mean()) if core.any() else 0.0
    return float(z_all[inside].mean()), zr, float(1 - core.sum() / n_in)
