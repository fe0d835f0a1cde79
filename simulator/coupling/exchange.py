"""Moving-boundary bounce-back on grains and the momentum-exchange force, as a halo filler.

No-slip on a moving grain (halfway bounce-back with the solid velocity, Ladd 1994, J. Fluid
Mech. 271, eq. 3.2 with c_s^2 = 1/3). For a boundary link (x_f, j), j pointing from the fluid
node x_f into the solid node s = x_f + e_j, the population that x_f pulls along opp(j) from s is

    f_opp(j)(s) := f*_j(x_f) - 6 w_j rho_0 (e_j . u_b),   u_b = U + Omega z x (x_b - X),

with f* the post-collision distributions the state stores, x_b = x_f + e_j / 2 the link midpoint
and (U, Omega, X) the grain's velocity, angular velocity and centre; rho_0 = ``rho_solid``, the
reference density, as in Ladd's rule (the local rho(x_f) differs by O(Ma^2), a change of
O(Ma^3) in f_opp, while summing it costs nine strided reads per link: 1.9 ms of a 256 x 320
step at Phi = 0.8). Writing that value into the
slot x_f pulls is all the pull kernel needs, exactly as for the straight walls of
:mod:`simulator.lbm.boundaries`.

Momentum exchange with the Galilean-invariant correction of Wen, Zhang, Tang, Fang & Tian 2014
(J. Comput. Phys. 266, 161, eq. 13): per link the fluid gives the grain, during one step,

    dP = (e_j - u_b) f*_j(x_f) - (e_opp(j) - u_b) f_opp(j)(s),

and the hydrodynamic force and torque (lattice units, dt = 1) are F = sum dP,
T = sum (x_b - X) x dP over the grain's links. Without the u_b terms (the classical rule) a
grain moving with a uniform flow would feel a spurious force ~ rho |U| per unit perimeter; with
them it feels none, because the bounced value is then the equilibrium the fluid already has.

Solid nodes hold the equilibrium at ``rho_solid`` and the local solid velocity: this keeps them
finite, keeps the run-time monitor meaningful and gives an uncovered node a sane starting state.
Fluid nodes never read a solid node except through a link, so these values do not enter the
fluid.

Two ways to run it, with the same fluid, forces and torques to round-off
(tests/coupling/test_fused.py):

- ``MovingGrains.apply``, a halo filler over the mapping's link list (the reference): the solid
  fill, then one write per link. It must come after the periodic fillers in
  ``Fluid.boundaries``: link values are written into the exact slot the fluid node pulls, which
  is a halo column for a link that crosses the periodic edge in x. The fused kernel then
  collides every node, the solid ones included.
- :func:`stream_with_grains` (the coupled step's): no link list, the links are found from the
  owner map as the lattice is scanned once
  (:func:`simulator.coupling.owner_scan.bounce_back_owned`), and the fused kernel
  collides every node, vectorised, as for a pure fluid; the solid nodes' equilibrium is written
  only where the stored state is read (:func:`fill_solid`). At Phi = 0.8 this removed the link
  search, the link pass and the solid fill from the step (benchmarks/coupled.md).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numba import njit, prange

from simulator.coupling.mapping import KERNEL, Mapping, map_grains, nearest_image
from simulator.coupling.owner_scan import SCAN_BLOCKS, _bounce, bounce_back_owned
from simulator.laps import no_lap
from simulator.lbm import solver
from simulator.lbm.stream import stream_collide
from simulator.lbm.lattice import EX, EY, OPP, W


@njit(inline="always", error_model="numpy")
def solid_velocity(g, y, x, nx, pos, vel, omega):
    """(u_x, u_y, r_x, r_y): u = U + Omega z x r of grain g at interior node (y, x), with the
    lever arm r = x_node - X (nearest periodic image in x)."""
    rx = nearest_image(x - 0.5 - pos[g, 0], nx)
    ry = y - 0.5 - pos[g, 1]
    return vel[g, 0] - omega[g] * ry, vel[g, 1] + omega[g] * rx, rx, ry


@njit(inline="always", error_model="numpy")
def set_equilibrium(f, y, x, rho, ux, uy, ex, ey, w):
    """f_q(y, x) = w_q rho (1 + 3 e.u + 9/2 (e.u)^2 - 3/2 u^2)."""
    uu = ux * ux + uy * uy
    for q in range(9):
        eu = ex[q] * ux + ey[q] * uy
        f[q, y, x] = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * uu)


@njit(**KERNEL)
def fill_solid_equilibrium(f, nx, pos, vel, omega, solid_start, solid_y, solid_x, rho_solid,
                           ex, ey, w):
    """f_q(s) = w_q rho_solid (1 + 3 e.u + 9/2 (e.u)^2 - 3/2 u^2) on every solid node, with
    u = U + Omega z x (x_s - X) of its grain."""
    for g in range(solid_start.shape[0] - 1):
        for m in range(solid_start[g], solid_start[g + 1]):
            y = solid_y[m]
            x = solid_x[m]
            ux, uy, _, _ = solid_velocity(g, y, x, nx, pos, vel, omega)
            set_equilibrium(f, y, x, rho_solid, ux, uy, ex, ey, w)


@njit(parallel=True, **KERNEL)
def fill_solid_owned(f, nx, owner, pos, vel, omega, rho_solid):
    """:func:`fill_solid_equilibrium` on every interior node that ``owner`` gives a grain,
    found by one pass over the owner map, rows in parallel, instead of node lists rebuilt from
    a scan of each grain's box (benchmarks/coupled.md, "The run-time check in parallel"). The
    lattice's EX, EY, W are read as globals: Numba freezes them into constants, so that the
    nine directions unroll with their e_q known."""
    ny = f.shape[1] - 2
    for y in prange(1, ny + 1):
        row = owner[y]
        for x in range(1, nx + 1):
            g = row[x]
            if g >= 0:
                ux, uy, _, _ = solid_velocity(g, y, x, nx, pos, vel, omega)
                set_equilibrium(f, y, x, rho_solid, ux, uy, EX, EY, W)


@njit(**KERNEL)
def bounce_back_links(f, nx, owner, pos, vel, omega, r_h, link_start, link_y, link_x, link_dir,
                      ex, ey, opp, w, rho0, gi, interpolated, force, torque, mass):
    """Write the bounced population of every link into the slot its fluid node pulls, the
    momentum exchanged (Wen et al. 2014) into ``force[g]`` (N, 2) and ``torque[g]`` (N,), and
    the mass the links give the fluid, sum (f_opp - f_j), into ``mass[g]`` (N,). ``gi`` = 1
    gives Wen's rule, 0 the classical one, dP = e_j (f_j + f_opp); ``interpolated``: the
    bounce of :func:`_bounce`."""
    for g in range(link_start.shape[0] - 1):
        fx_sum = 0.0
        fy_sum = 0.0
        t_sum = 0.0
        m_sum = 0.0
        for k in range(link_start[g], link_start[g + 1]):
            j = link_dir[k]
            y = link_y[k]
            x = link_x[k]
            dpx, dpy, dt, dm = _bounce(f, y, x, opp[j], j, ex[j], ey[j], w[j], g, nx, pos, vel,
                                       omega, rho0, gi, interpolated, r_h,
                                       owner[y - ey[j], x - ex[j]])
            fx_sum += dpx
            fy_sum += dpy
            t_sum += dt
            m_sum += dm
        force[g, 0] = fx_sum
        force[g, 1] = fy_sum
        torque[g] = t_sum
        mass[g] = m_sum


@dataclass(frozen=True)
class MovingGrains:
    """Grains as a boundary of the fluid step: ``apply(f, nx)`` like the walls.

    ``pos_lu`` (N, 2), ``vel_lu`` (N, 2), ``omega_lu`` (N,) are the grains' centres, velocities
    and angular velocities in lattice units (read, never written); ``force_lu`` (N, 2) and
    ``torque_lu`` (N,) are written by every ``apply``: the momentum the grains receive from the
    fluid during the stream that follows (see :func:`hydrodynamic_forces`); ``mass_lu`` (N,) the
    mass the moving-wall terms give the fluid in that stream (zero at rest; used by
    :func:`simulator.coupling.refill.move_grains` to keep the fluid mass exact); ``share_lu``
    (N,) the mass each link of a grain gives its fluid end's rest population in the next fused
    stream (:func:`stream_with_grains`; written by ``move_grains`` when the mapping does not
    list its links, zero otherwise).

    ``apply`` runs them as the last halo filler (the mapping must list its links);
    :func:`stream_with_grains` is the other way of the module docstring.

    ``interpolated`` selects the interpolated bounce-back of :func:`_bounce` (the wall where the
    link meets the circle of radius r_h) instead of the halfway rule (scene key ``boundary:
    interpolated``).

    ``galilean_invariant`` selects Wen et al.'s exchange; False (what the coupled step uses)
    gives the classical one, which together with the covering/uncovering impulses of ``move_grains`` conserves fluid
    + grain momentum exactly but makes the force noisier (see :mod:`simulator.coupling.refill`).
    """

    mapping: Mapping
    pos_lu: np.ndarray
    vel_lu: np.ndarray
    omega_lu: np.ndarray
    force_lu: np.ndarray
    torque_lu: np.ndarray
    mass_lu: np.ndarray
    share_lu: np.ndarray
    rho_solid: float
    galilean_invariant: bool
    interpolated: bool = False

    def __post_init__(self):
        n = self.mapping.n_grains
        for name, shape in (("pos_lu", (n, 2)), ("vel_lu", (n, 2)), ("omega_lu", (n,)),
                            ("force_lu", (n, 2)), ("torque_lu", (n,)),
                            ("mass_lu", (n,)), ("share_lu", (n,))):
            a = getattr(self, name)
            if a.shape != shape or a.dtype != np.float64:
                raise ValueError(f"{name} must be a float64 array of shape {shape}, got "
                                 f"{a.dtype} {a.shape}")
        if not (self.rho_solid > 0):
            raise ValueError(f"rho_solid={self.rho_solid!r} must be > 0 (the fluid's mean density)")

    @classmethod
    def build(cls, pos_lu, radius_lu, ny: int, nx: int, vel_lu=None, omega_lu=None, *,
              gap_lu: float, galilean_invariant: bool, rho_solid: float = 1.0,
              links: bool = True, interpolated: bool = False) -> "MovingGrains":
        """Map the grains and allocate the force buffers (velocities default to rest).
        ``gap_lu``: contact minus hydrodynamic radius [nodes]; ``galilean_invariant``: the
        exchange (class docstring). ``links=False``: the mapping counts its links without listing them (for
        :func:`stream_with_grains` only); ``interpolated``: the boundary (class docstring)."""
        mapping = map_grains(pos_lu, radius_lu, ny, nx, gap_lu, links)
        n = mapping.n_grains
        pos = np.array(pos_lu, dtype=np.float64).reshape(n, 2)
        vel = np.zeros((n, 2)) if vel_lu is None else np.array(vel_lu, np.float64).reshape(n, 2)
        omega = np.zeros(n) if omega_lu is None else np.array(omega_lu, np.float64).reshape(n)
        return cls(mapping=mapping, pos_lu=pos, vel_lu=vel, omega_lu=omega,
                   force_lu=np.zeros((n, 2)), torque_lu=np.zeros(n), mass_lu=np.zeros(n),
                   share_lu=np.zeros(n), rho_solid=rho_solid, galilean_invariant=galilean_invariant,
                   interpolated=interpolated)

    def apply(self, f: np.ndarray, nx: int) -> None:
        m = self.mapping
        if not m.links:
            raise ValueError("these grains' mapping does not list its links (links=False): run "
                             "them with stream_with_grains, not as a halo filler")
        fill_solid_equilibrium(f, nx, self.pos_lu, self.vel_lu, self.omega_lu, m.solid_start,
                               m.solid_y, m.solid_x, self.rho_solid, EX, EY, W)
        # After the solid fill: link slots live in solid nodes (or their halo images).
        bounce_back_links(f, nx, m.owner, self.pos_lu, self.vel_lu, self.omega_lu, m.r_h,
                          m.link_start, m.link_y, m.link_x, m.link_dir, EX, EY, OPP, W,
                          self.rho_solid, float(self.galilean_invariant), self.interpolated,
                          self.force_lu, self.torque_lu, self.mass_lu)


def stream_with_grains(fluid: "solver.Fluid", state: "solver.FluidState",
                       grains: MovingGrains, lap=no_lap) -> "solver.FluidState":
    """One fluid step with the grains found from the owner map: the halo fillers of ``fluid``
    (walls, periodicity; not the grains, see :func:`with_grains` for the other way), the
    bounce-back into the slots fluid nodes pull (:func:`bounce_back_owned`), then the fused
    kernel on every node. Writes ``grains.force_lu``, ``torque_lu``, ``mass_lu`` as ``apply``
    does and returns the new state (the input one is consumed, as by
    :func:`simulator.lbm.solver.step`), whose solid nodes hold no state of the grains' until
    :func:`fill_solid`. ``lap(part)`` after each of the three (:mod:`simulator.laps`)."""
    solver.fill_halo(fluid, state)
    lap("halo")
    m = grains.mapping
    bounce_back_owned(state.f, state.nx, m.owner, grains.pos_lu, grains.vel_lu, grains.omega_lu,
                      m.r_h, grains.rho_solid, float(grains.galilean_invariant),
                      grains.interpolated, grains.share_lu, grains.force_lu, grains.torque_lu,
                      grains.mass_lu, SCAN_BLOCKS)
    lap("owner_scan")
    r = fluid.relaxation
    stream_collide(state.f, state.f_next, state.nx, r.s_e, r.s_eps, r.s_q, r.s_nu,
                   fluid.force_lu[0], fluid.force_lu[1])
    lap("stream_collide")
    return solver.swapped(state)


def fill_solid(state: "solver.FluidState", grains: MovingGrains) -> None:
    """f_eq(rho_solid, u_s) on the solid nodes of ``state.f`` (the stored state), where
    :func:`stream_with_grains` leaves the collision of what they pulled: for whatever reads the
    stored state there (the run-time monitor; a diagnostic that streams it, which then sees the
    moving wall next to a fluid node). Not needed by the steps themselves; ~ one solid fill, so
    run it where the state is read, not every step (left unfilled, the bounced slots mixed into
    old states reached |rho - 1| = 0.12 on a solid node in tests/coupling/test_acceptance.py)."""
    m = grains.mapping
    fill_solid_owned(state.f, state.nx, m.owner, grains.pos_lu, grains.vel_lu, grains.omega_lu,
                     grains.rho_solid)


def hydrodynamic_forces(grains: MovingGrains) -> tuple[np.ndarray, np.ndarray]:
    """Copies of (force (N, 2), torque (N,)) in lattice units from the last ``apply``.

    ``apply`` runs at the start of :func:`simulator.lbm.solver.step`, so after a step these are
    the momentum exchanged during that step's streaming. Applying twice on the same ``f`` (as
    :func:`simulator.lbm.solver.pre_collision` does) gives the same values: the filler reads
    only fluid nodes and writes only solid slots.
    """
    return grains.force_lu.copy(), grains.torque_lu.copy()


def with_grains(fluid, grains: MovingGrains):
    """``fluid`` (a :class:`simulator.lbm.solver.Fluid`) with ``grains`` as its last boundary,
    replacing a previous :class:`MovingGrains`: after the periodic and wall fillers, as
    :meth:`MovingGrains.apply` requires. Cheap; call it after every :func:`move_grains`."""
    others = tuple(b for b in fluid.boundaries if not isinstance(b, MovingGrains))
    return replace(fluid, boundaries=others + (grains,))
