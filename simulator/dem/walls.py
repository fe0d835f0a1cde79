"""Walls of the shear cell: a fixed rough bottom and a mobile top wall under imposed stress.

Bottom: grains of kind BOTTOM glued in place (inv_mass = 0, zero velocity): a rough fixed wall.

Top: a rigid wall of mass M per unit depth at height y_w, either
  * ``MODE_ROUGH``: grains of kind TOP glued to it (the dry-shear top wall), or
  * ``MODE_FLAT``: a flat line y = y_w touching the grains with the (FREE, TYPE_FLAT_WALL) row of the law
    table (frictionless in the paper's immersed set-up),
moving horizontally at the imposed velocity vx (0 when it only confines) and vertically by

    M d^2 y_w / dt^2 = F_y + F_y^ext - sigma_s L_x,                               (walls eq.)

where F_y is the vertical force of the grains on the wall (per unit depth), F_y^ext the external
(hydrodynamic) force on the wall's glued grains (a rough wall immersed in a fluid is pushed by
the fluid it displaces; without it the wall moves freely through the fluid and pumps it through
the packing), and sigma_s L_x the imposed confining force. The horizontal reaction F_x is recorded: -F_x / L_x is the shear stress
the wall transmits, an independent check of the contact stress in the control volume.
``MODE_FIXED`` is a top wall that does not move (used by conservation tests).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from simulator.dem.particles import BOTTOM, TOP, Particles

#: top-wall modes (TopWall.mode)
MODE_NONE = 0
MODE_ROUGH = 1
MODE_FLAT = 2
MODE_FIXED = 3
#: indices of TopWall.state
Y, VY, FX, FY = 0, 1, 2, 3
#: indices of TopWall.params
PARAM_MASS, PARAM_SIGMA_S, PARAM_VX, PARAM_MODE = 0, 1, 2, 3


@dataclass(frozen=True)
class TopWall:
    """state = [y_w (m), vy (m s-1), F_x, F_y (N m-1, force of the grains on the wall)];
    params = [mass (kg m-1), sigma_s (Pa), vx (m s-1), mode]; xi (N,) the tangential spring
    elongation of each grain on a flat wall [m] (contact history; sized by
    ``integrate.make_system``). Contents change in place."""

    state: np.ndarray
    params: np.ndarray
    xi: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def y(self) -> float:
        return float(self.state[Y])

    @property
    def mode(self) -> int:
        return int(self.params[PARAM_MODE])

    def set_velocity_x(self, vx_si: float) -> None:
        self.params[PARAM_VX] = vx_si


def make_top_wall(mode: int, y_si: float, mass_si: float = np.inf, sigma_s_si: float = 0.0,
                  vx_si: float = 0.0) -> TopWall:
    """Refuses a non-positive mass or negative stress for a wall that moves."""
    if mode in (MODE_ROUGH, MODE_FLAT):
        if not mass_si > 0 or not np.isfinite(mass_si):
            raise ValueError(f"top wall mass_si must be finite and > 0 (got {mass_si}); "
                             "the mass of one layer of grains is a good choice")
        if not sigma_s_si >= 0:
            raise ValueError(f"sigma_s must be >= 0 Pa (got {sigma_s_si})")
    return TopWall(state=np.array([y_si, 0.0, 0.0, 0.0]),
                   params=np.array([mass_si, sigma_s_si, vx_si, float(mode)]))


def no_wall() -> TopWall:
    return make_top_wall(MODE_NONE, 0.0)


@njit(cache=True, error_model="numpy")
def wall_kick(state, params, length_x, half_dt, ext_force, kind):
    """Half-step velocity update of the wall, eq. (walls eq.); a fixed or absent wall stays."""
    mode = int(params[PARAM_MODE])
    if mode == MODE_ROUGH or mode == MODE_FLAT:
        f_ext = 0.0
        if mode == MODE_ROUGH:
            for i in range(kind.shape[0]):
                if kind[i] == TOP:
                    f_ext += ext_force[i, 1]
        state[VY] += half_dt * (state[FY] + f_ext - params[PARAM_SIGMA_S] * length_x) / params[PARAM_MASS]


@njit(cache=True, error_model="numpy")
def carry_glued(vel, kind, state, params):
    """Glued TOP grains move with a rough wall (written: vel of the TOP grains)."""
    if int(params[PARAM_MODE]) != MODE_ROUGH:
        return
    for i in range(kind.shape[0]):
        if kind[i] == TOP:
            vel[i, 0] = params[PARAM_VX]
            vel[i, 1] = state[VY]


@njit(cache=True, error_model="numpy")
def collect_wall_force(force, kind, state, params):
    """F_x, F_y of the grains on a rough wall = sum of the contact forces on its glued grains.

    Adds to state[FX], state[FY] (the flat wall's contribution is added by the plane loop)."""
    if int(params[PARAM_MODE]) != MODE_ROUGH:
        return
    fx = 0.0
    fy = 0.0
    for i in range(kind.shape[0]):
        if kind[i] == TOP:
            fx += force[i, 0]
            fy += force[i, 1]
    # force[i] on a glued grain is the force the free grains exert on the wall through it
    state[FX] += fx
    state[FY] += fy


def check_glued(p: Particles, length_x: float) -> None:
    """Refuse overlapping glued grains of the same wall (a wall layer must be a valid packing)."""
    for kind in (BOTTOM, TOP):
        idx = np.flatnonzero(p.kind == kind)
        if idx.size < 2:
            continue
        x = p.pos[idx, 0]
        y = p.pos[idx, 1]
        r = p.radius[idx]
        dx = x[:, None] - x[None, :]
        dx -= length_x * np.rint(dx / length_x)
        d = np.hypot(dx, y[:, None] - y[None, :])
        gap = d - (r[:, None] + r[None, :])
        np.fill_diagonal(gap, np.inf)
        k = np.unravel_index(np.argmin(gap), gap.shape)
        # a relative tolerance: touching grains laid side by side round off to -1e-16 d
        if gap[k] < -1e-9 * r.max():
            raise ValueError(
                f"glued grains {idx[k[0]]} and {idx[k[1]]} of the {('', 'bottom', 'top')[kind]} "
                f"wall overlap by {-gap[k]:.3e} m (must be <= 0); space wall grains by at least "
                "the sum of their radii")
