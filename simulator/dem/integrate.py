"""Velocity-Verlet integration of grains (translation + rotation) and of the top wall.

One step (``_advance`` runs many of them in one compiled call, so that Python is not in the loop):

    v += dt/2 (F + F_ext)/m,   omega += dt/2 (T + T_ext)/I      (free grains; glued: inv_m = 0)
    wall: vy_w += dt/2 (F_y - sigma_s L)/M;  glued TOP grains take the wall velocity
    x += dt v (x wrapped into [0, L)),   y_w += dt vy_w
    rebuild the neighbour list if a grain moved more than skin/2 (spring elongations carried over)
    xi += dt v_t(n+1/2)  (tangential springs, with the slip of the velocities x moved with)
    F, T = contact forces (pair law on the listed pairs [+ flat wall]) at the predicted velocities
           v + dt/2 (F_old + F_ext)/m; wall force F_w
    v += dt/2 (F + F_ext)/m, ...; wall half kick

Velocity-dependent forces (damping, regularized friction) are evaluated with the predicted
full-step velocities v(n+1/2) + dt/2 a(n): with the half-step velocities alone (the common DEM
shortcut) the damping lags by dt/2 and e = 0.3 came out 4 % low at dt = t_c/50 (measured); the
predictor makes that error O(dt^2). Conservative forces are unaffected, so the scheme stays
symplectic for them; the tangential spring is one of them: its elongation advances with the same
half-step velocities as the positions, so an undamped sticking contact conserves energy (tested).

Time step: dt = fraction * t_c, with t_c = pi/omega' the binary contact duration of the lightest
pair (two smallest free grains). ``DEFAULT_DT_FRACTION`` = 1/50 is justified by
``tests/dem/test_integrate.py``: at that step the restitution and contact duration of a head-on
collision are within 1 % of the analytic values and the energy drift of an elastic packing over
1e4 steps is below 1e-3. A step above the linear stability bound of this scheme is refused. The
bound (:func:`stable_dt`) is the largest dt at which the one-step map above, applied to a damped
oscillator x'' = -w^2 x - 2 c x', has spectral radius <= 1, taken over the two modes of every
pair type a free grain meets:
    normal:      w = omega0 = sqrt(kn / m_eff),               c = zeta_n omega0
    tangential:  w = omega_t = sqrt(kt / m_t), m_t = m_eff/3,  c = gamma_t / (2 m_t) = 3 zeta_t omega0
(m_t: the slip of two disks accelerates by translation and by rotation, 1/m_t = sum 1/m + r^2/I
= 3/m_eff). For this predictor scheme the bound is 2/omega0 without damping, 1.32/omega0 at
e = 0.5, and 1/(2c) for pure damping, half the textbook 1/c of a plain explicit step.
The default (t_c/50 = 0.064/omega0, zeta_t = 1, kt = kn/2) is 2.6x below the tangential bound of
one contact (0.165/omega0). The bounds are per contact: a grain with Z sliding contacts feels up to
Z times the tangential damping rate, so zeta_t Z must stay below ~2.6 in the worst case; in
practice contacts are not aligned and zeta_t = 1 runs, while zeta_t = 2 made the packing chatter and
never come to rest (measured without the spring: compaction did not finish in 2e6 steps).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.dem.neighbours import (NeighbourList, make_neighbour_list, needs_rebuild, rebuild,
                                      rebuild_pairs)
from simulator.dem.particles import FREE, Particles

DEFAULT_DT_FRACTION = 1.0 / 50.0


@dataclass(frozen=True)
class DEMSystem:
    """Everything a DEM run evolves. ``clock`` = [steps taken, time (s)]."""

    particles: Particles
    wall: wl.TopWall
    neighbours: NeighbourList
    law: np.ndarray
    length_x: float
    dt_si: float
    clock: np.ndarray

    @property
    def time(self) -> float:
        return float(self.clock[1])

    @property
    def steps(self) -> int:
        return int(self.clock[0])


def _lightest_pairs(p: Particles, law: np.ndarray):
    """(m_eff, law row) of the lightest pair for each type a free grain can touch."""
    m = np.sort(p.mass[p.free])
    if m.size == 0:
        raise ValueError("the system has no free grain")
    m_pair = m[0] * m[1] / (m[0] + m[1]) if m.size > 1 else m[0]
    rows = [(m_pair, law[FREE, FREE])]
    rows += [(m[0], law[FREE, t]) for t in range(1, law.shape[0])]
    return rows


def contact_time(p: Particles, law: np.ndarray) -> float:
    """t_c = pi / omega' of the lightest grain-grain pair [s] (sets the step)."""
    m_eff, row = _lightest_pairs(p, law)[0]
    omega0 = math.sqrt(row[ct.KN] / m_eff)
    return math.pi / (omega0 * math.sqrt(1.0 - row[ct.ZETA_N] ** 2))


def _step_map(dt: float, w: float, c: float) -> np.ndarray:
    """One step of the scheme on x'' = -w^2 x - 2 c x' as a matrix on (x, v, a_old)."""
    def step(x, v, a):
        v_half = v + 0.5 * dt * a
        x = x + dt * v_half
        a_new = -w * w * x - 2.0 * c * (v_half + 0.5 * dt * a)   # predicted velocity
        return x, v_half + 0.5 * dt * a_new, a_new
    return np.array([step(*e) for e in np.eye(3)]).T


def oscillator_bound(w: float, c: float) -> float:
    """Largest dt at which the scheme is stable on x'' = -w^2 x - 2 c x' [s] (bisection on the
    spectral radius of :func:`_step_map`; inf when w = c = 0)."""
    if w == 0.0 and c == 0.0:
        return math.inf
    def stable(dt):
        return np.max(np.abs(np.linalg.eigvals(_step_map(dt, w, c)))) <= 1.0 + 1e-9
    lo, hi = 0.0, 4.0 / max(w, c)
    while stable(hi):
        lo, hi = hi, 2.0 * hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def stable_dt(p: Particles, law: np.ndarray) -> float:
    """Linear stability bound of the scheme over the normal and tangential modes of all pair
    types a free grain meets [s] (module docstring)."""
    bound = math.inf
    for m_eff, row in _lightest_pairs(p, law):
        omega0 = math.sqrt(row[ct.KN] / m_eff)
        omega_t = math.sqrt(3.0 * row[ct.KT] / m_eff)
        bound = min(bound, oscillator_bound(omega0, row[ct.ZETA_N] * omega0),
                    oscillator_bound(omega_t, 3.0 * row[ct.ZETA_T] * omega0))
    return bound


def choose_dt(p: Particles, law: np.ndarray, fraction: float = DEFAULT_DT_FRACTION,
              dt_si: float | None = None) -> float:
    """dt = fraction * t_c, or the requested dt_si; refused above the stability bound."""
    bound = stable_dt(p, law)
    if dt_si is None:
        if not 0 < fraction:
            raise ValueError(f"dt fraction must be > 0 (got {fraction})")
        dt_si = fraction * contact_time(p, law)
    if not 0 < dt_si <= bound:
        raise ValueError(f"dt_si = {dt_si:.4e} s is outside the stable range (0, {bound:.4e}] s "
                         f"(t_c = {contact_time(p, law):.4e} s); use dt_si <= {bound:.4e} s, "
                         f"or a fraction of t_c (default {DEFAULT_DT_FRACTION:.3g})")
    return dt_si


@njit(cache=True, error_model="numpy")
def _kick(vel, omega, force, torque, ext_force, ext_torque, inv_mass, inv_inertia, half_dt):
    for i in range(vel.shape[0]):
        vel[i, 0] += half_dt * (force[i, 0] + ext_force[i, 0]) * inv_mass[i]
        vel[i, 1] += half_dt * (force[i, 1] + ext_force[i, 1]) * inv_mass[i]
        omega[i] += half_dt * (torque[i] + ext_torque[i]) * inv_inertia[i]


@njit(cache=True, error_model="numpy")
def _drift(pos, vel, dt, length_x):
    for i in range(pos.shape[0]):
        x = pos[i, 0] + dt * vel[i, 0]
        pos[i, 0] = x - length_x * math.floor(x / length_x)
        pos[i, 1] += dt * vel[i, 1]


@njit(cache=True, error_model="numpy")
def _forces(pos, vel, omega, vel_half, omega_half, dt, radius, inv_mass, kind, law, length_x,
            pairs, n_pairs, xi, constants, xi_wall, force, torque, wall_state, wall_params):
    """F, T of all contacts and the force of the grains on the top wall (written in place), with
    the spring elongations xi (pairs), xi_wall (flat wall) advanced by dt at vel_half, omega_half
    (see ``contacts.accumulate_pair_forces``; ``constants``: the listed pairs' law constants)."""
    force[:] = 0.0
    torque[:] = 0.0
    wall_state[wl.FX] = 0.0
    wall_state[wl.FY] = 0.0
    ct.accumulate_pair_forces(pairs, n_pairs, pos, vel, omega, vel_half, omega_half, dt, radius,
                              constants, length_x, xi, force, torque)
    if int(wall_params[wl.PARAM_MODE]) == wl.MODE_FLAT:
        fx, fy = ct.accumulate_plane_forces(wall_state[wl.Y], 1, wall_params[wl.PARAM_VX],
                                            wall_state[wl.VY], pos, vel, omega, vel_half,
                                            omega_half, dt, radius, inv_mass, kind, law, xi_wall,
                                            force, torque)
        wall_state[wl.FX] += fx
        wall_state[wl.FY] += fy
    wl.collect_wall_force(force, kind, wall_state, wall_params)


@njit(cache=True, error_model="numpy")
def _first_half(dt, length_x, pos, vel, omega, force, torque, ext_force, ext_torque, inv_mass,
                inv_inertia, kind, wall_state, wall_params):
    """Half kick of grains and wall, then the drift of both."""
    half = 0.5 * dt
    _kick(vel, omega, force, torque, ext_force, ext_torque, inv_mass, inv_inertia, half)
    wl.wall_kick(wall_state, wall_params, length_x, half, ext_force, kind)
    wl.carry_glued(vel, kind, wall_state, wall_params)
    _drift(pos, vel, dt, length_x)
    wall_state[wl.Y] += dt * wall_state[wl.VY]


@njit(cache=True, error_model="numpy")
def _second_half(dt, length_x, pos, vel, omega, force, torque, ext_force, ext_torque, radius,
                 inv_mass, inv_inertia, kind, law, wall_state, wall_params, pairs, n_pairs, xi,
                 constants, xi_wall, vel_pred, omega_pred):
    """Forces at the new positions and predicted velocities (springs advanced at the half-step
    velocities vel, omega), then the closing half kick. vel_pred, omega_pred: scratch."""
    half = 0.5 * dt
    vel_pred[:] = vel
    omega_pred[:] = omega
    _kick(vel_pred, omega_pred, force, torque, ext_force, ext_torque, inv_mass, inv_inertia, half)
    _forces(pos, vel_pred, omega_pred, vel, omega, dt, radius, inv_mass, kind, law, length_x,
            pairs, n_pairs, xi, constants, xi_wall, force, torque, wall_state, wall_params)
    _kick(vel, omega, force, torque, ext_force, ext_torque, inv_mass, inv_inertia, half)
    wl.wall_kick(wall_state, wall_params, length_x, half, ext_force, kind)
    wl.carry_glued(vel, kind, wall_state, wall_params)


@njit(cache=True, error_model="numpy")
def _advance(n_steps, dt, length_x, pos, vel, omega, force, torque, ext_force, ext_torque,
             radius, inv_mass, inv_inertia, kind, law, wall_state, wall_params,
             pairs, count, xi, constants, xi_wall, ref_pos, skin, cell_size, builds):
    """Run up to n_steps velocity-Verlet steps. Returns the number done: fewer than n_steps only
    when a neighbour build overflows ``pairs``; that step then stops after its drift, with the
    list unchanged, and the caller grows the list and calls :func:`_second_half`."""
    vel_pred = np.empty_like(vel)
    omega_pred = np.empty_like(omega)
    for s in range(n_steps):
        _first_half(dt, length_x, pos, vel, omega, force, torque, ext_force, ext_torque,
                    inv_mass, inv_inertia, kind, wall_state, wall_params)
        if needs_rebuild(pos, ref_pos, length_x, skin):
            if rebuild_pairs(pos, radius, kind, inv_mass, law, length_x, cell_size, skin, pairs,
                             count, xi, constants) > pairs.shape[0]:
                return s
            ref_pos[:] = pos
            builds[0] += 1
        _second_half(dt, length_x, pos, vel, omega, force, torque, ext_force, ext_torque,
                     radius, inv_mass, inv_inertia, kind, law, wall_state, wall_params, pairs,
                     count[0], xi, constants, xi_wall, vel_pred, omega_pred)
    return n_steps


def compute_forces(s: DEMSystem) -> None:
    """Evaluate the contact forces of the current positions and velocities, springs not
    advanced (only cut back where they exceed the Coulomb limit of the new normal force; needed
    once before stepping and after any change of positions or velocities made outside
    :func:`advance`)."""
    p, nl = s.particles, s.neighbours
    _forces(p.pos, p.vel, p.omega, p.vel, p.omega, 0.0, p.radius, p.inv_mass, p.kind, s.law,
            s.length_x, nl.pairs, nl.n_pairs, nl.xi, nl.constants, s.wall.xi, p.force, p.torque,
            s.wall.state, s.wall.params)


def advance(s: DEMSystem, n_steps: int) -> DEMSystem:
    """Advance n_steps steps; returns the system (a new one only if the neighbour list grew).

    ``particles.ext_force`` / ``ext_torque`` are held constant over the call (the hydrodynamic
    force of a coupled step)."""
    p = s.particles
    done = 0
    while done < n_steps:
        nl = s.neighbours
        k = _advance(n_steps - done, s.dt_si, s.length_x, p.pos, p.vel, p.omega, p.force,
                     p.torque, p.ext_force, p.ext_torque, p.radius, p.inv_mass, p.inv_inertia,
                     p.kind, s.law, s.wall.state, s.wall.params, nl.pairs, nl.count, nl.xi,
                     nl.constants, s.wall.xi, nl.ref_pos, nl.skin, nl.cell_size, nl.builds)
        if k < n_steps - done:
            # overflow during the build of step k: grow the list, then finish that step
            s = replace(s, neighbours=rebuild(nl, p, s.length_x, s.law))
            nl = s.neighbours
            _second_half(s.dt_si, s.length_x, p.pos, p.vel, p.omega, p.force, p.torque,
                         p.ext_force, p.ext_torque, p.radius, p.inv_mass, p.inv_inertia, p.kind,
                         s.law, s.wall.state, s.wall.params, nl.pairs, nl.n_pairs, nl.xi,
                         nl.constants, s.wall.xi, np.empty_like(p.vel), np.empty_like(p.omega))
            k += 1
        done += k
        s.clock[0] += k
        s.clock[1] += k * s.dt_si
    return s


def make_system(p: Particles, law: np.ndarray, length_x: float, wall: wl.TopWall | None = None,
                dt_si: float | None = None, dt_fraction: float = DEFAULT_DT_FRACTION,
                skin: float | None = None) -> DEMSystem:
    """Validate, build the neighbour list, choose dt and evaluate the initial forces."""
    if not length_x > 0:
        raise ValueError(f"length_x must be > 0 (got {length_x})")
    if np.any(law[..., ct.KN] <= 0):
        raise ValueError("every stiffness kn_si in the law table must be > 0")
    if np.any(law[..., ct.KT] < 0):
        raise ValueError("every tangential stiffness kt in the law table must be >= 0")
    wl.check_glued(p, length_x)
    wall = wl.no_wall() if wall is None else wall
    if wall.xi.shape != (p.n,):
        wall = replace(wall, xi=np.zeros(p.n))
    dt = choose_dt(p, law, dt_fraction, dt_si)
    skin = 0.2 * float(np.mean(p.radius)) if skin is None else skin
    s = DEMSystem(particles=p, wall=wall, neighbours=make_neighbour_list(p, length_x, skin, law),
                  law=law, length_x=float(length_x), dt_si=dt, clock=np.zeros(2))
    wl.carry_glued(p.vel, p.kind, wall.state, wall.params)
    compute_forces(s)
    return s
