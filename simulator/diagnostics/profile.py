"""Grain velocity profile, shear rate by a linear fit and its linearity (R^2)."""
from __future__ import annotations

import numpy as np

from simulator.dem.particles import FREE, Particles
from simulator.diagnostics.packing import ControlVolume


def velocity_profile(p: Particles, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean v_x of the free grains in horizontal slices (by centre); NaN for an empty slice."""
    f = p.kind == FREE
    k = np.digitize(p.pos[f, 1], edges) - 1
    ok = (k >= 0) & (k < edges.size - 1)
    nb = edges.size - 1
    cnt = np.bincount(k[ok], minlength=nb)
    sx = np.bincount(k[ok], weights=p.vel[f][ok, 0], minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(cnt > 0, sx / cnt, np.nan)
    return 0.5 * (edges[1:] + edges[:-1]), u


def slice_edges(cv: ControlVolume, d_mean: float) -> np.ndarray:
    """Slices about one diameter thick tiling the control volume."""
    nb = max(int(round((cv.y1 - cv.y0) / d_mean)), 2)
    return np.linspace(cv.y0, cv.y1, nb + 1)


def fit_shear_rate(y: np.ndarray, u: np.ndarray) -> tuple[float, float, float]:
    """Least-squares line u = gamma_dot y + u0 through the slice means; returns
    (gamma_dot [s-1], u0 [m s-1], R^2). NaN slices are skipped."""
    ok = np.isfinite(u)
    y, u = y[ok], u[ok]
    if y.size < 2:
        return float("nan"), float("nan"), float("nan")
    slope, intercept = np.polyfit(y, u, 1)
    res = u - (slope * y + intercept)
    ss_tot = np.sum((u - u.mean()) ** 2)
    r2 = 1.0 - np.sum(res**2) / ss_tot if ss_tot > 0 else float("nan")
    return float(slope), float(intercept), float(r2)

