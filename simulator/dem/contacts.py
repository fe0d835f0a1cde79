"""Contact laws of the paper's Appendix A, extended by a tangential spring, and the one generic
loop that applies them.

Normal force, eq. (A9):   F_N = (-kn delta_ij - gamma_n d(delta_ij)/dt) n_ij   while in contact,
written here with the overlap h = -delta > 0 and the repulsive magnitude
    fn = kn h + gamma_n dh/dt.
It is *not* clipped at zero, exactly as (A9) is written: the contact then lasts t_c = pi/omega'
and the restitution is e = exp(-zeta pi / sqrt(1 - zeta^2)) (tested).

Tangential force: eq. (A10) with an elastic spring and contact history (Cundall & Strack 1979),

    F_T = -min(|kt xi + gamma_t v_t|, mu_s |F_N|) s,   s = sign(kt xi + gamma_t v_t) t_ij,
    d(xi)/dt = v_t while in contact,  xi = 0 when the pair separates,
    |kt xi| <= mu_s |F_N|   (xi is cut back to the Coulomb limit when it would exceed it),

where v_t is the slip speed of i on j at the contact point along t_ij and xi the spring
elongation accumulated since the contact formed. In 2D the tangent plane is the line along t, so
xi is stored as its component along the *current* t: it turns with the contact (the projection
onto the current tangent with its length kept), and a pair rolling rigidly keeps its spring.
While the trial force |kt xi + gamma_t v_t| stays below mu_s |F_N| the contact sticks (static
friction, a displacement of at most mu_s |F_N| / kt); above it the contact slides at the Coulomb
force mu_s |F_N|, and cutting xi back makes sliding dissipate the spring energy beyond the limit.
kt = 0 is exactly the paper's regularized Coulomb law (A10), F_T = -min(gamma_t |v_t|, mu_s |F_N|) t
(tested to reproduce the pre-spring code bitwise).

Why the spring: with (A10) alone friction is mobilized only through gamma_t |v_t|, so at the small
slip speeds of slow flows most contacts carry far less than mu_s |F_N|. In the dry-shear study at
I ~ 1e-3 (400 grains, mu_s = 0.4, kn = 1e3 sigma_s, e = 0.5, zeta_t = 1) this gave mu = 0.207 and
Phi = 0.832 instead of the paper's mu_c = 0.280, Phi_c = 0.812, with a tangential-force anisotropy
a_t of only 0.02: the regularization speed mu_s |F_N| / gamma_t was ~7x the typical slip speed.
gamma_t cannot be raised to fix it: the explicit step bounds it (zeta_t = 2 made packings chatter).
A spring mobilizes friction by displacement instead of speed, independently of the shear rate.

Damping is given per pair of types as a damping ratio zeta, so that every pair, whatever the
grain sizes, has the requested restitution:  gamma = 2 zeta sqrt(m_eff kn),
m_eff = m_i m_j / (m_i + m_j) (= m_i against a glued grain or a wall), and
zeta_n = -ln e / sqrt(pi^2 + ln^2 e). The tangential stiffness is given as kt / kn.

Parameters are a table ``law[type_i, type_j, :] = (kn, zeta_n, zeta_t, mu_s, kt)`` over the types
FREE, BOTTOM, TOP (particle kinds) and TYPE_FLAT_WALL (the flat top wall), so that e.g. the top wall is
frictionless while grains have mu_s = 0.4. The force loop over listed pairs reads each pair's
constants from the neighbour list (:mod:`simulator.dem.pair_law`), computed there at each build.

Why the law is a module-level function and not a kernel argument: Numba can take a jitted
function as an argument, but a kernel compiled that way is recompiled in every process (its cache
misses; measured with numba 0.68). The generic loops below therefore call the law by name
(``constant_force``, its constants from ``pair_law.constants``); another law is a different pair
of these functions with its own row of the table, and no loop changes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from simulator.dem import pair_law as pl
from simulator.dem.neighbours import NeighbourList
from simulator.dem.particles import BOTTOM, FREE, TOP, Particles

#: the law-table type of the flat top wall (after the particle kinds FREE, BOTTOM, TOP)
TYPE_FLAT_WALL = 3
N_TYPES = 4
#: the law table's columns, defined with the pair constants in :mod:`simulator.dem.pair_law`
KN, ZETA_N, ZETA_T, MU_S, KT, N_LAW = pl.KN, pl.ZETA_N, pl.ZETA_T, pl.MU_S, pl.KT, pl.N_LAW

#: kt / kn. 0.5 keeps the tangential frequency omega_t = sqrt(kt / m_t) = sqrt(3 kt / m_eff)
#: (m_t = m_eff / 3 for disks: the slip accelerates by translation and by rotation) at 1.2 times
#: the normal one, so the step chosen from t_c resolves both (omega_t dt = 0.08 at t_c/50), and
#: it lets a sticking contact store at most mu_s |F_N| / kt = 2 mu_s h (~1e-3 d at kn = 1e3 sigma_s)
#: before it slides, far below the slip a contact sees in its lifetime: friction is mobilized at
#: any shear rate. The result does not hinge on the value: in the dry-shear study at I ~ 1e-3
#: (400 grains), kt/kn = 0.5 gave mu = 0.276 +- 0.006, Phi = 0.810 and kt/kn = 1 gave
#: mu = 0.277 +- 0.006, Phi = 0.814 (paper: 0.280, 0.812); kt = 0 (A10) gave 0.214, 0.829.
DEFAULT_KT_RATIO = 0.5


def damping_ratio(restitution: float) -> float:
    """zeta = -ln e / sqrt(pi^2 + ln^2 e) for a linear spring-dashpot (A9); e in (0, 1]."""
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"restitution must lie in (0, 1] (got {restitution}); "
                         "e = 1 is elastic, smaller values dissipate")
    ln_e = math.log(restitution)
    return -ln_e / math.sqrt(math.pi**2 + ln_e**2)


def contact_duration(kn_si: float, m_eff_si: float, restitution: float) -> float:
    """Binary contact duration t_c = pi / omega', omega' = omega0 sqrt(1 - zeta^2) [s]."""
    zeta = damping_ratio(restitution)
    return math.pi / (math.sqrt(kn_si / m_eff_si) * math.sqrt(1.0 - zeta**2))


@dataclass(frozen=True)
class PairLaw:
    """Material parameters of one pair of types.

    kn_si: normal stiffness [N m-2, per unit depth]; restitution: e in (0, 1];
    mu_s: Coulomb friction coefficient (0.4 grain-grain, 0 with the top wall in the paper);
    zeta_t: tangential damping ratio, gamma_t = 2 zeta_t sqrt(m_eff kn); None takes zeta_n, the
    usual gamma_t = gamma_n choice;
    kt_ratio: tangential spring stiffness kt / kn (0: the paper's law A10 without spring).
    """

    kn_si: float
    restitution: float = 0.5
    mu_s: float = 0.4
    zeta_t: float | None = None
    kt_ratio: float = DEFAULT_KT_RATIO

    def __post_init__(self):
        if not self.kn_si > 0:
            raise ValueError(f"kn_si must be > 0 (got {self.kn_si}); give the normal stiffness "
                             "in N m-2 (per unit depth), e.g. 1e3 to 1e4 times sigma_s")
        damping_ratio(self.restitution)
        if not self.mu_s >= 0:
            raise ValueError(f"mu_s must be >= 0 (got {self.mu_s})")
        if self.zeta_t is not None and not self.zeta_t >= 0:
            raise ValueError(f"zeta_t must be >= 0 (got {self.zeta_t})")
        if not self.kt_ratio >= 0:
            raise ValueError(f"kt_ratio = kt/kn must be >= 0 (got {self.kt_ratio}); 0 is the "
                             f"law A10 without tangential spring, {DEFAULT_KT_RATIO} the default")

    def row(self) -> np.ndarray:
        zn = damping_ratio(self.restitution)
        zt = zn if self.zeta_t is None else self.zeta_t
        return np.array([self.kn_si, zn, zt, self.mu_s, self.kt_ratio * self.kn_si])


def law_table(grain: PairLaw, bottom: PairLaw | None = None, top: PairLaw | None = None,
              plane: PairLaw | None = None) -> np.ndarray:
    """(N_TYPES, N_TYPES, N_LAW) symmetric table; walls default to the grain-grain law.

    Glued-glued entries are left at the grain law; such pairs are never formed (see neighbours).
    """
    table = np.empty((N_TYPES, N_TYPES, N_LAW))
    table[:, :] = grain.row()
    for t, law in ((BOTTOM, bottom), (TOP, top), (TYPE_FLAT_WALL, plane)):
        if law is not None:
            table[FREE, t] = table[t, FREE] = law.row()
    return table


@njit(cache=True, inline="always", error_model="numpy")
def constant_force(overlap, vn, vt, xi, kn, gamma_n, kt, gamma_t, mu_s):
    """Scalar pair law: (A9) and (A10) with the tangential spring (module docstring), given the
    pair's constants (:func:`simulator.dem.pair_law.constants`).

    overlap > 0, vn = d(overlap)/dt, vt = slip speed of i along t, xi = spring elongation already
    advanced over the step (xi_old + v_t dt). Returns (fn, ft, xi): fn > 0 repulsive along -n on
    grain i, ft along t on grain i, and xi cut back to |kt xi| <= mu_s |fn|.
    With kt = 0, ft is bit for bit the (A10) value -sign(vt) min(gamma_t |vt|, mu_s |fn|).
    """
    fn = kn * overlap + gamma_n * vn
    trial = kt * xi + gamma_t * vt
    limit = mu_s * abs(fn)
    ft = min(abs(trial), limit)
    if kt * abs(xi) > limit:
        # the spring cannot hold more than the Coulomb force: the excess slides (dissipated)
        xi = math.copysign(limit / kt, xi)
    return fn, -math.copysign(ft, trial), xi


@njit(cache=True, inline="always", error_model="numpy")
def pair_force(overlap, vn, vt, xi, m_eff, law):
    """:func:`constant_force` of a pair with effective mass m_eff and law row ``law``."""
    kn, gamma_n, kt, gamma_t, mu_s = pl.constants(m_eff, law)
    return constant_force(overlap, vn, vt, xi, kn, gamma_n, kt, gamma_t, mu_s)


@njit(cache=True, inline="always", error_model="numpy")
def slip_velocity(i, j, nx, ny, overlap, vel, omega, radius):
    """(vn, vt) of the contact i-j with normal n: approach speed and slip speed of i on j at the
    contact point along t = (-ny, nx) (lever arms r - overlap/2, which keeps angular momentum
    exact)."""
    spin = omega[i] * (radius[i] - 0.5 * overlap) + omega[j] * (radius[j] - 0.5 * overlap)
    rvx = vel[i, 0] - vel[j, 0] - spin * ny
    rvy = vel[i, 1] - vel[j, 1] + spin * nx
    return rvx * nx + rvy * ny, -rvx * ny + rvy * nx


@njit(cache=True, inline="always", error_model="numpy")
def pair_geometry(i, j, pos, vel, omega, radius, length_x):
    """Contact geometry of grains i, j (minimum image in x).

    Returns (in_contact, nx, ny, dist, overlap, vn, vt): n = unit vector i -> j, t = (-ny, nx),
    overlap = r_i + r_j - dist, vn = relative normal approach speed, vt = slip speed of i on j at
    the contact point (see :func:`slip_velocity`).
    """
    dx = pos[j, 0] - pos[i, 0]
    dx -= length_x * np.rint(dx / length_x)
    dy = pos[j, 1] - pos[i, 1]
    rsum = radius[i] + radius[j]
    d2 = dx * dx + dy * dy
    if d2 >= rsum * rsum:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    dist = math.sqrt(d2)
    nx = dx / dist
    ny = dy / dist
    overlap = rsum - dist
    vn, vt = slip_velocity(i, j, nx, ny, overlap, vel, omega, radius)
    return True, nx, ny, dist, overlap, vn, vt


@njit(cache=True, error_model="numpy")
def accumulate_pair_forces(pairs, n_pairs, pos, vel, omega, vel_half, omega_half, dt, radius,
                           constants, length_x, xi, force, torque):
    """The generic contact loop: adds the pair law of every touching pair to force, torque.

    constants (n_pairs, 5): each listed pair's (kn, gamma_n, kt, gamma_t, mu_s), as the
    neighbour list keeps them (:func:`simulator.dem.pair_law.fill_constants`).

    vel, omega: the velocities the damping sees (the integrator's predicted full-step ones);
    vel_half, omega_half: the velocities the positions moved with over the last step, which
    advance the spring elongation, xi[k] += v_t dt (dt = 0: evaluate without advancing).
    Writes force (N, 2) and torque (N,) (accumulates; the caller zeroes them) and xi (n_pairs,)
    (the elongation of listed pair k, 0 for a pair not in contact).
    Newton's third law holds pair by pair, so total momentum is conserved to round-off.
    """
    for k in range(n_pairs):
        i = pairs[k, 0]
        j = pairs[k, 1]
        touch, nx, ny, dist, overlap, vn, vt = pair_geometry(i, j, pos, vel, omega, radius,
                                                             length_x)
        if not touch:
            xi[k] = 0.0
            continue
        vt_half = slip_velocity(i, j, nx, ny, overlap, vel_half, omega_half, radius)[1]
        fn, ft, xi[k] = constant_force(overlap, vn, vt, xi[k] + vt_half * dt,
                                       constants[k, pl.C_KN], constants[k, pl.C_GAMMA_N],
                                       constants[k, pl.C_KT], constants[k, pl.C_GAMMA_T],
                                       constants[k, pl.C_MU_S])
        fx = -fn * nx - ft * ny
        fy = -fn * ny + ft * nx
        force[i, 0] += fx
        force[i, 1] += fy
        force[j, 0] -= fx
        force[j, 1] -= fy
        torque[i] += (radius[i] - 0.5 * overlap) * ft
        torque[j] += (radius[j] - 0.5 * overlap) * ft


@njit(cache=True, error_model="numpy")
def accumulate_plane_forces(y_wall, side, vx_wall, vy_wall, pos, vel, omega, vel_half,
                            omega_half, dt, radius, inv_mass, kind, law, xi, force, torque):
    """Flat horizontal wall at y = y_wall acting on the free grains with the same pair law.

    side = +1: the wall is above the grains (normal n = +y); side = -1: below. The wall has
    infinite mass in the contact (m_eff = m_i). Velocities and dt as in
    :func:`accumulate_pair_forces`; xi (N,) is the spring elongation of grain i on the wall
    (written; 0 when not touching). Returns the force (fx, fy) on the wall.
    """
    wall_fx = 0.0
    wall_fy = 0.0
    ny = float(side)
    for i in range(pos.shape[0]):
        if kind[i] != FREE:
            continue
        dist = (y_wall - pos[i, 1]) * ny
        overlap = radius[i] - dist
        if overlap <= 0.0:
            xi[i] = 0.0
            continue
        lever = radius[i] - overlap
        rvx = vel[i, 0] - vx_wall - omega[i] * lever * ny
        rvy = vel[i, 1] - vy_wall
        vn = rvy * ny
        vt = -rvx * ny
        vt_half = -(vel_half[i, 0] - vx_wall - omega_half[i] * lever * ny) * ny
        fn, ft, xi[i] = pair_force(overlap, vn, vt, xi[i] + vt_half * dt, 1.0 / inv_mass[i],
                                   law[FREE, TYPE_FLAT_WALL])
        fx = -ft * ny
        fy = -fn * ny
        force[i, 0] += fx
        force[i, 1] += fy
        torque[i] += lever * ft
        wall_fx -= fx
        wall_fy -= fy
    return wall_fx, wall_fy


@njit(cache=True, error_model="numpy")
def _contact_list(pairs, n_pairs, pos, vel, omega, radius, inv_mass, kind, law, length_x, xi,
                  out):
    """Fills out[c] = (i, j, fn, ft, nx, ny, dist, overlap) for touching pairs; returns count.
    Reads the spring elongations xi without advancing them."""
    c = 0
    for k in range(n_pairs):
        i = pairs[k, 0]
        j = pairs[k, 1]
        touch, nx, ny, dist, overlap, vn, vt = pair_geometry(i, j, pos, vel, omega, radius,
                                                             length_x)
        if not touch:
            continue
        fn, ft, _ = pair_force(overlap, vn, vt, xi[k], 1.0 / (inv_mass[i] + inv_mass[j]),
                               law[kind[i], kind[j]])
        out[c, 0] = i
        out[c, 1] = j
        out[c, 2] = fn
        out[c, 3] = ft
        out[c, 4] = nx
        out[c, 5] = ny
        out[c, 6] = dist
        out[c, 7] = overlap
        c += 1
    return c


@dataclass(frozen=True)
class ContactSet:
    """Touching grain pairs for diagnostics (no plane-wall contacts).

    i, j: grain indices; fn [N m-1] repulsive normal force; ft [N m-1] tangential force on i
    along t = (-ny, nx); normal (nc, 2): unit vector i -> j; dist: centre distance [m];
    overlap [m]. The force on i is f = -fn n + ft t and the branch vector is l = x_i - x_j = -dist n.
    """

    i: np.ndarray
    j: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    normal: np.ndarray
    dist: np.ndarray
    overlap: np.ndarray

    @property
    def n(self) -> int:
        return self.i.shape[0]

    def force_on_i(self) -> np.ndarray:
        t = np.stack([-self.normal[:, 1], self.normal[:, 0]], axis=1)
        return -self.fn[:, None] * self.normal + self.ft[:, None] * t


def contact_list(p: Particles, nl: NeighbourList, law: np.ndarray,
                 length_x: float) -> ContactSet:
    """Evaluate the pair law on the listed pairs (with their spring elongations, not advanced)
    at the current velocities and return the touching ones."""
    n_pairs = nl.n_pairs
    out = np.empty((max(n_pairs, 1), 8))
    c = _contact_list(nl.pairs, n_pairs, p.pos, p.vel, p.omega, p.radius, p.inv_mass, p.kind,
                      law, length_x, nl.xi, out)
    out = out[:c]
    return ContactSet(i=out[:, 0].astype(np.int64), j=out[:, 1].astype(np.int64),
                      fn=out[:, 2].copy(), ft=out[:, 3].copy(), normal=out[:, 4:6].copy(),
                      dist=out[:, 6].copy(), overlap=out[:, 7].copy())
