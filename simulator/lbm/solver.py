"""The fluid time step, composed of the parts a scene needs.

    step:  boundaries fill the halo  ->  fused stream-collide (MRT, eqs. A3, A5-A7)  ->  swap
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from simulator.lbm import fields, monitor
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.stream import stream_collide


def lattice_size(name: str, value) -> int:
    """A lattice dimension: an integer >= 2 (a float like 64.0 is accepted, 64.5 is not)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer, float)) \
            or float(value) != int(value) or int(value) < 2:
        raise ValueError(f"lattice size {name}={value!r} must be an integer number of nodes >= 2")
    return int(value)


@dataclass(frozen=True)
class FluidState:
    """Distributions before the step (``f``) and the buffer the step writes (``f_next``).

    A step returns a new state over the same two arrays, swapped: the input state is consumed
    (its buffers now hold the new data). Copy the arrays to keep a snapshot.
    """

    f: np.ndarray
    f_next: np.ndarray
    nx: int
    step: int = 0

    @classmethod
    def from_interior(cls, f_interior: np.ndarray) -> "FluidState":
        """State whose post-collision distributions are ``f_interior[9, ny, nx]``."""
        f = fields.padded(f_interior)
        return cls(f=f, f_next=f.copy(), nx=f_interior.shape[2])

    @classmethod
    def at_equilibrium(cls, rho, ux, uy) -> "FluidState":
        return cls.from_interior(fields.equilibrium(rho, ux, uy))

    @classmethod
    def uniform(cls, ny, nx, rho: float = 1.0, ux: float = 0.0, uy: float = 0.0) -> "FluidState":
        """A lattice of ``ny`` x ``nx`` nodes at equilibrium with uniform density and velocity."""
        shape = (lattice_size("ny", ny), lattice_size("nx", nx))
        if not (np.isfinite(rho) and rho > 0):
            raise ValueError(f"rho={rho!r} must be a finite density > 0 (lattice units, 1 = rho_f)")
        return cls.at_equilibrium(np.full(shape, float(rho)), np.full(shape, float(ux)), np.full(shape, float(uy)))

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx) of the interior lattice."""
        return self.f.shape[1] - 2, self.nx

    def interior(self) -> np.ndarray:
        """View of the post-collision distributions ``(9, ny, nx)``."""
        return self.f[:, 1:-1, 1:self.nx + 1]


@dataclass(frozen=True)
class Fluid:
    """What the fluid step needs: relaxation rates, halo fillers, a uniform body force."""

    relaxation: Relaxation
    boundaries: tuple = field(default_factory=make_boundaries)
    force_lu: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        if len(self.force_lu) != 2 or not np.all(np.isfinite(self.force_lu)):
            raise ValueError(f"force_lu={self.force_lu!r} must be two finite numbers (F_x, F_y)")


def fill_halo(fluid: Fluid, state: FluidState) -> None:
    """Run the halo fillers of ``fluid`` on ``state.f`` (in their order)."""
    for boundary in fluid.boundaries:
        boundary.apply(state.f, state.nx)


def swapped(state: FluidState) -> FluidState:
    """The state after a kernel wrote ``state.f_next``: buffers swapped, one step more."""
    return FluidState(f=state.f_next, f_next=state.f, nx=state.nx, step=state.step + 1)


def step(fluid: Fluid, state: FluidState) -> FluidState:
    fill_halo(fluid, state)
    r = fluid.relaxation
    stream_collide(state.f, state.f_next, state.nx, r.s_e, r.s_eps, r.s_q, r.s_nu, *fluid.force_lu)
    return swapped(state)


def pre_collision(fluid: Fluid, state: FluidState) -> np.ndarray:
    """Distributions ``(9, ny, nx)`` that the next collision will see: fill the halo, stream.

    Filling the halo here is harmless: the next :func:`step` fills it again from the same data.
    """
    fill_halo(fluid, state)
    return fields.streamed(state.f, state.nx)


def advance(fluid: Fluid, state: FluidState, n_steps: int, *, check_every: int = 100,
            rho_dev_max: float = 0.1, mach_max: float = 0.3) -> FluidState:
    """``n_steps`` steps with the instability monitor every ``check_every`` steps and at the end.

    The monitor's default bounds are loose run-time guards; the design bounds (Mach_max, tau
    window) are enforced before the run by :mod:`simulator.units`.
    """
    return monitored(state, n_steps, lambda s: step(fluid, s), check_every=check_every,
                     rho_dev_max=rho_dev_max, mach_max=mach_max)


def monitored(state: FluidState, n_steps: int, one_step, *, check_every: int,
              rho_dev_max: float, mach_max: float, tidy=None) -> FluidState:
    """``n_steps`` of ``one_step(state) -> state`` with the instability monitor every
    ``check_every`` steps and at the end; ``tidy(state)`` (optional) just before each check,
    for a step that leaves nodes the monitor must not read as they are (the fused grain step's
    solid nodes)."""
    if n_steps < 0 or int(n_steps) != n_steps:
        raise ValueError(f"n_steps={n_steps!r} must be a non-negative integer")
    for k in range(int(n_steps)):
        state = one_step(state)
        if (k + 1) % check_every == 0 or k + 1 == n_steps:
            if tidy is not None:
                tidy(state)
            monitor.check(state.f, state.nx, state.step, rho_dev_max, mach_max)
    return state
