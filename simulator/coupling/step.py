"""The coupled LBM-DEM time step (paper, Appendix A): sub-cycling and the light-grain remedies.

One lattice step of duration dt (the fluid's, from :mod:`simulator.units`):

    1. hold   the hydrodynamic force of the last exchange, averaged over two lattice steps,
              plus the grains' own external force (and the virtual-mass term, if asked), in
              ``Particles.ext_force`` / ``ext_torque`` (SI);
    2. DEM    ``n_sub`` velocity-Verlet sub-steps of dt / n_sub with that force held;
    3. move   the grains on the lattice: covered fluid leaves, uncovered nodes are refilled
              (:func:`simulator.coupling.refill.move_grains`), impulse per grain;
    4. fluid  one stream-collide step of the fluid nodes, the grains' moving bounce-back found
              from the owner map just before it (:func:`simulator.coupling.exchange.
              stream_with_grains`; ``fused=False``: as the last halo filler over a link list,
              the reference the fused path is tested against);
    5. force  classical momentum exchange over the links + covering/uncovering impulses
              (lattice units), converted to SI at the next ``hold``.

Which exchange. The classical exchange plus the impulses is exactly what the fluid loses, so
fluid + grain momentum is conserved to round-off (:func:`momentum_lu`; Wen's Galilean-invariant
rule misses by 5e-3 for a free disk, see :mod:`simulator.coupling.refill`). The price: the
impulses rho u_s (N_cov - N_unc) arrive step by step, so a grain co-moving with a uniform flow
feels up to ~27x the Stokes scale rho nu U in one step while the mean is 0.4 % of it and its
velocity stays within 0.75 % of U (tests/coupling/test_step.py); Wen's exchange alone gives
<= 1e-6 per step but does not conserve momentum.

Why the two-step average (``average=True``, the default). With s_nu = 1/tau close to 2 the
stress moments flip sign every step, (1 - s_nu)^n, and the momentum exchange carries that
period-2 component; a grain that answers it through its bounce-back velocity pumps it. Measured
(single disk, R = 8, 64^2, constant force 1e-4): with the one-step force every density ratio
diverges at tau = 0.51 (rho_s/rho_f = 3 after 1500 steps, 0.5 after 100), 0.5 also at tau = 0.55
(100 steps); r = 0.5 at tau = 0.8 after 8000 steps (the slower added-mass instability, see
:mod:`simulator.coupling.light`). Holding (F_n + F_(n-1))/2 cancels the alternating part and
halves the added-mass amplification: r = 0.2 ... 3 then run 1e4 steps at tau = 0.51, 0.55, 0.8
(tests/coupling/test_light.py). Momentum stays exact, with F_(n-1)/2 counted as in transit.

Sub-cycling. n_sub = ceil(dt / dt_DEM) with dt_DEM = min(fraction t_c, stable bound of the
Verlet scheme) from :mod:`simulator.dem.integrate` (t_c = pi/omega' of the lightest pair): the
largest DEM step both bounds allow, never a number chosen by hand.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from simulator.coupling.boundary import is_interpolated
from simulator.coupling.exchange import MovingGrains, fill_solid, stream_with_grains, with_grains
from simulator.coupling.light import added_mass_si, with_virtual_mass
from simulator.coupling.refill import move_fresh
from simulator.dem import integrate
from simulator.dem.particles import Particles
from simulator.laps import no_lap
from simulator.lbm import monitor, solver
from simulator.lbm.lattice import CS2, EX, EY
from simulator.units import LatticeUnits


class GrainInstabilityError(RuntimeError):
    """A grain's velocity left the window (non-finite or faster than the Mach guard)."""


#: What the run-time guards of a coupled run raise (:func:`check`): a run stopped by one is a
#: failed case with a message, not a crash (cli, shear cell, stability study).
GUARD_ERRORS = (monitor.InstabilityError, GrainInstabilityError)


# --------------------------------------------------------------------------- unit helpers
def mass_lu(units: LatticeUnits, m_si):
    """Mass per unit depth [kg m-1] -> lattice units, as F/a (F = m a with a = 1 lattice unit)."""
    a_unit_si = units.length_si(1.0) / units.time_si(1.0) ** 2
    return units.force_lu(np.asarray(m_si) * a_unit_si)


def torque_si(units: LatticeUnits, t_lu):
    """Torque per unit depth (lattice) -> N: a force times a lever arm."""
    return units.force_si(np.asarray(t_lu)) * units.length_si(1.0)


def subcycle_ratio(dt_lbm_si: float, particles: Particles, law: np.ndarray,
                   fraction: float = integrate.DEFAULT_DT_FRACTION) -> int:
    """DEM sub-steps per lattice step: ceil(dt / min(fraction t_c, Verlet stability bound))."""
    dt_dem = min(fraction * integrate.contact_time(particles, law),
                 integrate.stable_dt(particles, law))
    return max(1, math.ceil(dt_lbm_si / dt_dem * (1 - 1e-12)))


# --------------------------------------------------------------------------- model and state
@dataclass(frozen=True)
class Coupling:
    """What the coupled step needs besides the state (fixed at build time).

    fluid: the fluid step without grains (the grains are appended as its last boundary);
    units: lattice <-> SI; n_sub: DEM sub-steps per lattice step; mass_si (N,): the grains'
    true masses [kg m-1]; added_si (N,): virtual mass m_a [kg m-1] (0: remedy off);
    grain_force_si (N, 2): constant non-hydrodynamic force on the grains [N m-1] (e.g. reduced
    weight); average: hold (F_n + F_(n-1))/2 instead of F_n; fused: the bounce-back from the
    owner map and a stream-collide of the fluid nodes only (False: over the link list as a halo
    filler, same results to round-off, ~2x slower at Phi = 0.8, kept as the reference,
    benchmarks/coupled.md).
    """

    fluid: solver.Fluid
    units: LatticeUnits
    n_sub: int
    mass_si: np.ndarray
    added_si: np.ndarray
    grain_force_si: np.ndarray
    average: bool = True
    fused: bool = True


@dataclass(frozen=True)
class CoupledState:
    """fluid; grains (the lattice view, lattice units); dem (SI); force_lu (N, 3): the last
    exchange (F_x, F_y, T) in lattice units, not yet given to the grains; previous_lu (N, 3): the
    one before (for ``average``); vel_start_si, vel_before_si (N, 2): grain velocities before
    the last DEM sub-cycle and before the one before (for the virtual-mass acceleration); step:
    lattice steps taken."""

    fluid: solver.FluidState
    grains: MovingGrains
    dem: integrate.DEMSystem
    force_lu: np.ndarray
    previous_lu: np.ndarray
    vel_start_si: np.ndarray
    vel_before_si: np.ndarray
    step: int = 0


@njit(cache=True, error_model="numpy")
def _lattice_arrays(pos_si, vel_si, omega_si, dx, dt):
    """(pos / dx, vel dt / dx, omega dt, whether every position is finite), new arrays, in
    NumPy's order of operations (one compiled call instead of four NumPy ones per step)."""
    n = omega_si.shape[0]
    pos = np.empty((n, 2))
    vel = np.empty((n, 2))
    omega = np.empty(n)
    finite = True
    for g in range(n):
        for k in range(2):
            pos[g, k] = pos_si[g, k] / dx
            vel[g, k] = vel_si[g, k] * dt / dx
            finite &= math.isfinite(pos[g, k])
        omega[g] = omega_si[g] * dt
    return pos, vel, omega, finite


def lattice_view(units: LatticeUnits, p: Particles):
    """(pos, vel, omega) of the grains in lattice units."""
    return _lattice_arrays(p.pos, p.vel, p.omega, units.dx_si, units.dt_si)[:3]


def build(fluid: solver.Fluid, fluid_state: solver.FluidState, units: LatticeUnits,
          particles: Particles, law: np.ndarray, *, gap_lu: float,
          virtual_mass: float = 0.0, average: bool = True, grain_force_si=None,
          dt_fraction: float = integrate.DEFAULT_DT_FRACTION, wall=None, fused: bool = True,
          boundary: str = "bounce_back"):
    """(Coupling, CoupledState) for ``particles`` (SI, true masses) in ``fluid``.

    ``gap_lu``: contact minus hydrodynamic radius [nodes] (:mod:`simulator.coupling.mapping`).
    The DEM step is dt / n_sub with n_sub from :func:`subcycle_ratio`. ``average`` (default) holds
    the two-step mean force; ``virtual_mass`` = C_V > 0 adds C_V rho_f pi r_h^2 to the free
    grains (Schwarz et al. 2015, :mod:`simulator.coupling.light`; measured to help only with the
    one-step force and tau >~ 0.8, and to hurt with the average at tau <= 0.55: off by default).
    ``grain_force_si`` (N, 2) or (2,): constant force on the grains [N m-1]. ``fused``: see
    :class:`Coupling` (the link lists are built only for ``fused=False``). ``boundary``:
    ``bounce_back`` (halfway) or ``interpolated`` (:mod:`simulator.coupling.exchange`).
    """
    ny, nx = fluid_state.shape
    n = particles.n
    pos, vel, omega = lattice_view(units, particles)
    grains = MovingGrains.build(pos, particles.radius / units.dx_si, ny, nx, vel_lu=vel,
                                omega_lu=omega, gap_lu=gap_lu, galilean_invariant=False,
                                links=not fused, interpolated=is_interpolated(boundary))
    r_h_si = grains.mapping.r_h * units.dx_si
    added = virtual_mass * added_mass_si(r_h_si, units.rho_si, particles.kind)
    # without the remedy the DEM integrates the caller's Particles object itself
    dem_particles = with_virtual_mass(particles, added) if np.any(added) else particles
    n_sub = subcycle_ratio(units.dt_si, dem_particles, law, dt_fraction)
    dem = integrate.make_system(dem_particles, law, nx * units.dx_si, wall=wall,
                                dt_si=units.dt_si / n_sub)
    grain_force = np.zeros((n, 2)) if grain_force_si is None else \
        np.array(np.broadcast_to(grain_force_si, (n, 2)), dtype=np.float64)
    model = Coupling(fluid=fluid, units=units, n_sub=n_sub, mass_si=particles.mass.copy(),
                     added_si=added, grain_force_si=grain_force, average=average,
                     fused=fused)
    state = CoupledState(fluid=fluid_state, grains=grains, dem=dem, force_lu=np.zeros((n, 3)),
                         previous_lu=np.zeros((n, 3)), vel_start_si=particles.vel.copy(),
                         vel_before_si=particles.vel.copy())
    return model, state


# --------------------------------------------------------------------------- the step
@njit(cache=True, error_model="numpy")
def _hold(ext_force, ext_torque, force_lu, previous_lu, average, vel, vel_then, span_si,
          grain_force, added, rho_si, dx3, dt2, dx):
    """ext_force = F_SI(held) + grain force + m_a (U - U_then) / span, ext_torque = T_SI(held),
    held = (F_n + F_(n-1))/2 or F_n; the SI conversions of :mod:`simulator.units` in their
    order of operations (one compiled call instead of ten NumPy ones per step)."""
    for g in range(ext_torque.shape[0]):
        for k in range(3):
            held = 0.5 * (force_lu[g, k] + previous_lu[g, k]) if average else force_lu[g, k]
            f_si = held * rho_si * dx3 / dt2
            if k < 2:
                accel = (vel[g, k] - vel_then[g, k]) / span_si
                ext_force[g, k] = f_si + grain_force[g, k] + added[g] * accel
            else:
                ext_torque[g] = f_si * dx


def hold_forces(c: Coupling, s: CoupledState) -> None:
    """Write ext_force/ext_torque (SI) for the next DEM sub-cycle (step 1 of the docstring):
    with ``average`` the force and the acceleration it answers, both over two lattice steps."""
    p, u = s.dem.particles, c.units
    vel_then, span = (s.vel_before_si, 2.0 * u.dt_si) if c.average else (s.vel_start_si, u.dt_si)
    _hold(p.ext_force, p.ext_torque, s.force_lu, s.previous_lu, c.average, p.vel, vel_then, span,
          c.grain_force_si, c.added_si, u.rho_si, u.dx_si ** 3, u.dt_si ** 2, u.dx_si)


@njit(cache=True, error_model="numpy")
def _sum_exchange(force, torque, impulse, angular):
    out = np.empty((torque.shape[0], 3))
    for g in range(torque.shape[0]):
        out[g, 0] = force[g, 0] + impulse[g, 0]
        out[g, 1] = force[g, 1] + impulse[g, 1]
        out[g, 2] = torque[g] + angular[g]
    return out


def exchange(grains: MovingGrains, impulse: np.ndarray, angular: np.ndarray) -> np.ndarray:
    """(N, 3) force and torque the fluid gave each grain this step: links + cover/uncover."""
    return _sum_exchange(grains.force_lu, grains.torque_lu, impulse, angular)


def step(c: Coupling, s: CoupledState, lap=no_lap) -> CoupledState:
    """One coupled lattice step (see the module docstring); ``lap(part)`` after each part
    (:mod:`simulator.laps`: how ``bench coupled`` splits the step's time)."""
    hold_forces(c, s)
    vel_start = s.dem.particles.vel.copy()
    lap("hold")
    dem = integrate.advance(s.dem, c.n_sub)
    lap("dem")
    p = dem.particles
    pos, vel, omega, finite = _lattice_arrays(p.pos, p.vel, p.omega, c.units.dx_si, c.units.dt_si)
    if not finite:
        raise GrainInstabilityError(f"a grain's position is not finite after the DEM sub-steps "
                                    f"of lattice step {s.step}: the grains diverged; lower the "
                                    f"time step")
    grains, impulse, angular, _, _ = move_fresh(s.grains, s.fluid.f, s.fluid.nx, pos, vel, omega)
    lap("move")
    if c.fused:
        fluid = stream_with_grains(c.fluid, s.fluid, grains, lap)
    else:
        fluid = solver.step(with_grains(c.fluid, grains), s.fluid)
        lap("fluid")
    force_lu = exchange(grains, impulse, angular)
    lap("exchange")
    return CoupledState(fluid=fluid, grains=grains, dem=dem, force_lu=force_lu,
                        previous_lu=s.force_lu, vel_start_si=vel_start,
                        vel_before_si=s.vel_start_si, step=s.step + 1)


# --------------------------------------------------------------------------- running, checks
@njit(cache=True, error_model="numpy")
def _first_fast(vel_si, dt, dx, limit):
    """(index, |U| dt/dx / c_s) of the first grain not below ``limit`` (NaN included), or -1.
    Each grain is tested on its squared speed in m/s against the bound in m/s (no root or
    division per grain: the test runs every step); the speed is computed for the one found."""
    bound_si = limit * math.sqrt(CS2) * dx / dt
    bound2 = bound_si * bound_si
    for g in range(vel_si.shape[0]):
        if not vel_si[g, 0] * vel_si[g, 0] + vel_si[g, 1] * vel_si[g, 1] <= bound2:
            return g, math.hypot(vel_si[g, 0] * dt / dx, vel_si[g, 1] * dt / dx) / math.sqrt(CS2)
    return -1, 0.0


def check_grains(c: Coupling, s: CoupledState, mach_max: float = 0.3) -> None:
    """The grains' speed against the fluid's Mach guard (cheap: run it every step).

    Every step, because a diverging grain must be stopped before the DEM bins a non-finite
    position into its cell list."""
    g, speed = _first_fast(s.dem.particles.vel, c.units.dt_si, c.units.dx_si, mach_max)
    if g >= 0:
        remedy = ("average the force over two lattice steps (average=True): it removes the "
                  "period-2 exchange between light grains and the lattice"
                  if not c.average else "lower the Mach number (smaller time step)")
        raise GrainInstabilityError(
            f"grain {g} unstable at lattice step {s.step}: speed {speed:.4g} c_s exceeds the "
            f"guard {mach_max} c_s (M = {c.mass_si[g]:.3g} kg/m); {remedy}")


def check(c: Coupling, s: CoupledState, rho_dev_max: float = 0.1, mach_max: float = 0.3) -> None:
    """Run-time guards: the grains (:func:`check_grains`), then the fluid monitor, after the
    solid nodes of the fused step were given their equilibrium (the monitor scans every node;
    :func:`advance` ends with this, so its state is tidy for diagnostics too)."""
    check_grains(c, s, mach_max)
    if c.fused:
        fill_solid(s.fluid, s.grains)
    monitor.check(s.fluid.f, s.fluid.nx, s.step, rho_dev_max, mach_max)


def advance(c: Coupling, s: CoupledState, n_steps: int, check_every: int = 50,
            on_step=None, lap=no_lap) -> CoupledState:
    """``n_steps`` coupled steps; the grains are checked every step, the fluid every
    ``check_every`` steps and at the end; ``on_step(state)`` (optional) after every step;
    ``lap`` as for :func:`step` (the checks are part ``checks``)."""
    for k in range(int(n_steps)):
        s = step(c, s, lap)
        if on_step is not None:
            on_step(s)
        if (k + 1) % check_every == 0 or k + 1 == n_steps:
            check(c, s)
        else:
            check_grains(c, s)
        lap("checks")
    return s


def momentum_lu(c: Coupling, s: CoupledState) -> np.ndarray:
    """Total momentum (x, y) of fluid + grains in lattice units, with what is in transit.

    fluid nodes: sum_q e_q f_q; grains: M U (true mass); in transit: the exchange not yet given
    (F_n, + F_(n-1)/2 when averaging) and the virtual-mass term m_a dU_n (+ m_a dU_(n-1)/2 when
    averaging), dU_n the velocity change of the last sub-cycle. Conserved to round-off without
    external forces (tests/coupling/test_step.py)."""
    fi = s.fluid.interior()
    mask = s.grains.mapping.fluid_mask()
    p_fluid = np.array([np.tensordot(EX, fi, 1)[mask].sum(), np.tensordot(EY, fi, 1)[mask].sum()])
    _, vel, _ = lattice_view(c.units, s.dem.particles)
    m = mass_lu(c.units, c.mass_si)
    m_a = mass_lu(c.units, c.added_si)
    du = (s.dem.particles.vel - s.vel_start_si) * c.units.dt_si / c.units.dx_si
    transit = s.force_lu[:, :2]
    if c.average:
        du = du + 0.5 * (s.vel_start_si - s.vel_before_si) * c.units.dt_si / c.units.dx_si
        transit = transit + 0.5 * s.previous_lu[:, :2]
    return p_fluid + (m[:, None] * vel + m_a[:, None] * du + transit).sum(axis=0)
