"""Preparation of a shear cell: glued wall layers, random placement, compaction under sigma_s.

Everything is drawn from one ``numpy.random.Generator`` seeded by the caller, so a seed fixes the
packing exactly (same platform, same Numba build).

Compaction criterion: the packing is at rest when the agitation of the free grains and of the wall,
expressed as an inertial number, is below ``tol_inertial``:
    I_ke = v_rms sqrt(rho_s / sigma_s) < tol_inertial   (default 1e-4),
with v_rms = sqrt(2 E_k / sum m) (E_k including rotation, as an equivalent translational speed)
over the load-bearing free grains (at least 2 contacts), and the same for the wall speed. A grain
velocity v relative to the confining-pressure velocity scale sqrt(sigma_s/rho_s) is the inertial
number a flow with gamma_dot d = v would have, so 1e-4 is ten times below the slowest flow
studied (I = 1e-3): the remaining motion is negligible for it. Rattlers (fewer than 2 contacts)
are left out: they carry no stress, and with the tangential spring the skeleton freezes while a
few caged rattlers keep spinning (measured: one rattler at omega ~ 1 rad/s held I_ke at 4e-4 for
2e5 steps, the wall at rest to 1e-8 m/s). Until at least half of the free grains bear load the
packing is not at rest (a falling gas has almost no contacts).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from simulator.dem import walls as wl
from simulator.dem.contacts import contact_list
from simulator.dem.integrate import DEMSystem, advance, make_system
from simulator.dem.particles import (BOTTOM, FREE, TOP, Particles, concatenate,
                                     make_particles, polydisperse_diameters)


def glued_layer(length_x: float, d_mean: float, y_base: float, kind: int,
                rng: np.random.Generator, facing: int = +1) -> Particles:
    """A row of polydisperse grains side by side along the periodic x (a rough wall).

    Diameters are drawn until the row is full; the leftover length is shared evenly between the
    gaps, so neighbours never overlap and the widest gap (< dmax - dmin) is narrower than the
    smallest grain: no grain can leak through. facing = +1: grains sit on the line y = y_base and
    face up (bottom wall); -1: they hang below it (top wall).
    """
    diam = []
    total = 0.0
    while True:
        d = polydisperse_diameters(1, d_mean, rng)[0]
        if total + d > length_x:
            break
        diam.append(d)
        total += d
    diam = np.array(diam)
    if diam.size < 3:
        raise ValueError(f"length_x = {length_x:.4e} m holds fewer than 3 wall grains of mean "
                         f"diameter {d_mean:.4e} m; use length_x >= 4 d_mean")
    gap = (length_x - total) / diam.size
    x = np.cumsum(diam + gap) - 0.5 * diam - gap
    y = y_base + facing * 0.5 * diam
    pos = np.stack([x, y], axis=1)
    return make_particles(pos, 0.5 * diam, 1.0, kind=np.full(diam.size, kind))


def random_placement(radius: np.ndarray, length_x: float, y0: float, y1: float,
                     rng: np.random.Generator, max_tries: int = 2000) -> np.ndarray:
    """Random sequential addition of disks in [0, L) x [y0, y1], periodic in x, no overlap.

    Grains are placed largest first (the usual way to reach a loose but feasible packing).
    Raises if a grain finds no room after ``max_tries`` attempts (the band is too thin)."""
    order = np.argsort(-radius)
    pos = np.empty((radius.size, 2))
    placed = np.zeros(radius.size, bool)
    for k, i in enumerate(order):
        r = radius[i]
        if y1 - y0 < 2 * r:
            raise ValueError(f"placement band [{y0}, {y1}] m is thinner than a grain")
        for _ in range(max_tries):
            c = np.array([rng.uniform(0, length_x), rng.uniform(y0 + r, y1 - r)])
            others = order[:k]
            dx = pos[others, 0] - c[0]
            dx -= length_x * np.rint(dx / length_x)
            if np.all(dx**2 + (pos[others, 1] - c[1]) ** 2 >= (radius[others] + r) ** 2):
                pos[i] = c
                placed[i] = True
                break
        else:
            raise ValueError(f"no room for grain {k} of {radius.size} after {max_tries} tries; "
                             "make the placement band higher (lower the loose packing fraction)")
    return pos


@dataclass(frozen=True)
class CellGeometry:
    """Result of :func:`shear_cell`: the system and the numbers diagnostics need."""

    system: DEMSystem
    d_mean: float
    rho_s: float
    sigma_s: float
    y_bottom: float  # top of the bottom wall grains (highest point) [m]


def shear_cell(n_grains: int, length_x: float, d_mean: float, rho_s: float, law: np.ndarray,
               sigma_s: float, rng: np.random.Generator, top: int = wl.MODE_ROUGH,
               loose_fraction: float = 0.4, dt_fraction: float | None = None,
               y_base: float = 0.0) -> CellGeometry:
    """Bottom glued layer (standing on the line y = y_base), n_grains free grains placed at
    random, top wall above them.

    top = walls.MODE_ROUGH: a glued grain layer (dry shear); walls.MODE_FLAT: a flat wall. The wall mass
    is the mass of one layer of grains across the cell (rho_s L d), a choice that lets it follow
    the packing within a few contact times without adding much inertia.
    """
    if n_grains < 2:
        raise ValueError(f"n_grains must be >= 2 (got {n_grains})")
    for name, v in (("length_x", length_x), ("d_mean", d_mean), ("rho_s", rho_s),
                    ("sigma_s", sigma_s)):
        if not v > 0:
            raise ValueError(f"{name} must be > 0 (got {v})")
    bottom = glued_layer(length_x, d_mean, y_base, BOTTOM, rng)
    y_bottom = float(np.max(bottom.pos[:, 1] + bottom.radius))
    radius = 0.5 * polydisperse_diameters(n_grains, d_mean, rng)
    height = np.sum(np.pi * radius**2) / (loose_fraction * length_x)
    pos = random_placement(radius, length_x, y_bottom, y_bottom + height, rng)
    free = make_particles(pos, radius, rho_s)
    parts = [bottom, free]
    y_wall = y_bottom + height
    if top == wl.MODE_ROUGH:
        # the glued grains hang below the wall line: keep them clear of the placement band
        y_wall += 2.0 * d_mean / 1.6 * 1.01
        parts.append(glued_layer(length_x, d_mean, y_wall, TOP, rng, facing=-1))
    p = concatenate(parts)
    p = make_particles(p.pos, p.radius, rho_s, kind=p.kind)
    wall = wl.make_top_wall(top, y_wall, mass_si=rho_s * length_x * d_mean, sigma_s_si=sigma_s)
    kw = {} if dt_fraction is None else {"dt_fraction": dt_fraction}
    s = make_system(p, law, length_x, wall=wall, **kw)
    return CellGeometry(system=s, d_mean=d_mean, rho_s=rho_s, sigma_s=sigma_s,
                        y_bottom=y_bottom)


def agitation(s: DEMSystem, rho_s: float, sigma_s: float) -> float:
    """max(I_ke of the load-bearing grains, I_ke of the wall); see the module docstring."""
    p = s.particles
    c = contact_list(p, s.neighbours, s.law, s.length_x)
    z = np.bincount(c.i, minlength=p.n) + np.bincount(c.j, minlength=p.n)
    free = p.kind == FREE
    f = free & (z >= 2)
    if 2 * f.sum() < free.sum():
        return math.inf
    ek = 0.5 * np.sum(p.mass[f] * np.sum(p.vel[f] ** 2, axis=1)) \
        + 0.5 * np.sum(p.inertia[f] * p.omega[f] ** 2)
    v_rms = math.sqrt(2 * ek / np.sum(p.mass[f]))
    return max(v_rms, abs(s.wall.state[wl.VY])) * math.sqrt(rho_s / sigma_s)


def compact(cell: CellGeometry, tol_inertial: float = 1e-4, check_every: int = 200,
            max_steps: int = 2_000_000) -> tuple[DEMSystem, int]:
    """Advance with the wall at rest in x until :func:`agitation` < tol_inertial.

    Returns the system and the steps taken; raises if max_steps is reached (names the knob)."""
    s = cell.system
    s.wall.set_velocity_x(0.0)
    steps = 0
    # at least ~ one wall travel time before testing, so the initial gas is not mistaken for rest
    while steps < max_steps:
        s = advance(s, check_every)
        steps += check_every
        if steps > 20 * check_every and agitation(s, cell.rho_s, cell.sigma_s) < tol_inertial:
            return s, steps
    raise RuntimeError(f"compaction did not reach agitation < {tol_inertial} within {max_steps} "
                       "steps; raise max_steps or lower the restitution")
