"""Granular stress tensor in the control volume (paper, eq. B1).

Contact part (Love-Weber), compressive positive:
    sigma_ab = (1/A) sum_c w_c f_a l_b,   l = x_i - x_j (branch vector), f = force on i,
where w_c is the share of the branch vector that belongs to grains with their centre in the
control volume: (r_i - h/2)/|l| for i, (r_j - h/2)/|l| for j (h the overlap; the two shares sum to
1, so a contact between two grains of the volume counts fully).
Kinetic part, reported separately: sigma^k_ab = (1/A) sum_{i in V} m_i v'_a v'_b, with v' the
velocity fluctuation about the mean profile u(y).
Shear and normal stresses of the plane shear (flow along +x, gradient along +y):
    sigma_t = -(sigma_xy + sigma_yx)/2  (> 0 when the top moves +x),  sigma_n = sigma_yy,
    mu = sigma_t / sigma_n.
"""
from __future__ import annotations

import numpy as np

from simulator.dem.contacts import ContactSet
from simulator.dem.particles import FREE, Particles
from simulator.diagnostics.packing import ControlVolume


def contact_stress(c: ContactSet, p: Particles, cv: ControlVolume) -> np.ndarray:
    """2 x 2 contact stress [Pa] (per unit depth; see dem.particles)."""
    f = c.force_on_i()
    branch = -c.dist[:, None] * c.normal
    inside = cv.contains(p.pos[:, 1]) & (p.kind == FREE)
    lever = 0.5 * c.overlap
    w = (inside[c.i] * (p.radius[c.i] - lever) + inside[c.j] * (p.radius[c.j] - lever)) / c.dist
    return np.einsum("c,ca,cb->ab", w, f, branch) / cv.area


def kinetic_stress(p: Particles, cv: ControlVolume, slope: float, intercept: float) -> np.ndarray:
    """2 x 2 kinetic stress [Pa] about the mean profile u(y) = slope y + intercept."""
    inside = cv.contains(p.pos[:, 1]) & (p.kind == FREE)
    v = p.vel[inside].copy()
    v[:, 0] -= slope * p.pos[inside, 1] + intercept
    return np.einsum("i,ia,ib->ab", p.mass[inside], v, v) / cv.area


def shear_normal(sigma: np.ndarray) -> tuple[float, float, float]:
    """(sigma_t, sigma_n, mu) of a plane shear along x with gradient along y."""
    st = -0.5 * (sigma[0, 1] + sigma[1, 0])
    sn = sigma[1, 1]
    return float(st), float(sn), float(st / sn) if sn != 0 else float("nan")


def q_over_p(sigma: np.ndarray) -> float:
    """q/p from the principal values of the symmetric part: p = (s1+s2)/2, q = (s1-s2)/2; NaN
    where p = 0 (no stress in the volume, e.g. grains in free flight: q/p has no value)."""
    s = 0.5 * (sigma + sigma.T)
    ev = np.linalg.eigvalsh(s)
    p2 = ev[1] + ev[0]
    return float((ev[1] - ev[0]) / p2) if p2 != 0 else float("nan")
