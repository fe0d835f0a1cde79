"""Error against run time of the fluid and coupling benchmarks with known answers (issue 7).

Three problems, each at a ladder of resolutions, each level timed after a warm-up that
compiles the kernels (so the wall time is the run's, not Numba's):

- ``taylor_green``: decay rate of the kinetic energy of the doubly periodic vortex,
  E ~ exp(-4 nu k^2 t), on N x N nodes (N = wavelength), tau = 0.8, in diffusive scaling
  u0 = 0.64 / N (Mach ~ dx, as when dx is refined at fixed physical viscosity and time step
  ratio). Error: relative error of the fitted rate. Expected order 2: O(dx^2) + O(Ma^2). At
  fixed u0 = 0.01 instead the error stalls at ~5e-5 from N = 64 (the Mach error).
- ``poiseuille``: body-force channel between halfway walls, N nodes across, tau = 0.8. With
  the magic Lambda = 3/16 of the MRT the profile is exact up to round-off at every N (Ginzburg's
  result for parabolic flows), so the "order" is undefined: the error stays at round-off.
- ``drag``: fixed disk in a periodic box of side 4 d under a body force (square array of
  cylinders), d/dx = 8, 16, 32, tau = 1. Error: relative difference of the drag coefficient
  F / (mu U) / (1 - c) from the Sangani & Acrivos (1982) value for the hydrodynamic radius used
  (see tests/coupling/test_drag.py). Staircase bounce-back is first order in dx for a curved
  wall, but the error also oscillates with how the circle meets the lattice.
- ``drag_interpolated``: the same with the interpolated bounce-back on the exact circle
  (:mod:`simulator.coupling.exchange`). Its error falls below the precision of the published
  expansion by d/dx = 16 (:func:`simulator.studies.square_array.sangani_acrivos_precision`,
  ~5e-4 here), so the reference, not the boundary, limits what this benchmark resolves.
  Both drag benchmarks hold the cell Reynolds number fixed
  (:data:`simulator.studies.square_array.RE_CELL`): at a fixed speed the drag's inertial part
  would grow with the box (docs/records/square-array.md).

The observed order is the slope of log(error) against log(1/N) by least squares over the
levels whose error lies above twice the reference's precision (``reference_precision`` of each
row; the round-off of the float for the analytic references); NaN with fewer than two.
"""
from __future__ import annotations

import math
import time
from functools import partial

import numpy as np

from simulator.lbm import fields
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.solver import Fluid, FluidState, advance, pre_collision
from simulator.studies import square_array
from simulator.studies.square_array import sangani_acrivos

#: resolutions per benchmark (nodes per wavelength, per channel width, per disk diameter)
LEVELS = {"taylor_green": (16, 32, 64, 128, 256), "poiseuille": (8, 16, 32, 64),
          "drag": (8, 16, 32), "drag_interpolated": (8, 16, 32)}
#: below this the error is round-off and carries no order
ROUND_OFF = 1e-10


def taylor_green(n: int, tau: float = 0.8, u0: float | None = None) -> float:
    """Relative error of the energy decay rate of the Taylor-Green vortex on n x n nodes
    (u0 defaults to the diffusive scaling 0.64 / n)."""
    u0 = 0.64 / n if u0 is None else u0
    rel = Relaxation.mrt(tau)
    nu, k = rel.nu_lu, 2 * np.pi / n
    x = np.arange(n) + 0.5
    X, Y = np.meshgrid(x, x)
    ux = -u0 * np.cos(k * X) * np.sin(k * Y)
    uy = u0 * np.sin(k * X) * np.cos(k * Y)
    p = -u0**2 / 4 * (np.cos(2 * k * X) + np.cos(2 * k * Y))
    fluid = Fluid(rel)
    state = FluidState.at_equilibrium(1 + 3 * p, ux, uy)
    e_fold = 1 / (4 * nu * k * k)
    times, energy = [], []
    for _ in range(11):
        u, v = fields.velocity(pre_collision(fluid, state))
        times.append(state.step)
        energy.append((u * u + v * v).sum())
        state = advance(fluid, state, max(int(e_fold / 10), 1))
    # the first samples carry the transient of starting from equilibrium
    rate = -np.polyfit(times[2:], np.log(energy[2:]), 1)[0]
    return float(abs(rate / (4 * nu * k * k) - 1))


def poiseuille_errors(n: int, relaxation: Relaxation, u_max: float = 0.01) -> tuple[float, float]:
    """(velocity, shear stress) largest relative errors of body-force Poiseuille flow between
    halfway walls, n nodes across (2 along the flow), after 40 viscous times."""
    nu = relaxation.nu_lu
    fx = 8 * nu * u_max / n**2
    fluid = Fluid(relaxation, make_boundaries("walls"), force_lu=(fx, 0.0))
    # 40 viscous times n^2 / (nu pi^2): the slowest mode has decayed by e^-40
    state = advance(fluid, FluidState.uniform(n, 2), int(40 * n**2 / (nu * np.pi**2)) + 100)
    fi = pre_collision(fluid, state)
    ux, _ = fields.velocity(fi, fluid.force_lu)
    y = np.arange(n) + 0.5
    exact = fx / (2 * nu) * y * (n - y)  # walls exactly halfway: y = 0 and y = n
    _, sxy = fields.viscous_stress(fi, relaxation.s_nu, fluid.force_lu)
    stress_exact = 0.5 * fx * (n - 2 * y)  # rho nu du/dy
    return (float(np.abs(ux[:, 0] - exact).max() / exact.max()),
            float(np.abs(sxy[:, 0] - stress_exact).max() / np.abs(stress_exact).max()))


def poiseuille(n: int, tau: float = 0.8, u_max: float = 0.01) -> float:
    """Largest relative velocity error of body-force Poiseuille flow, n nodes across (MRT)."""
    return poiseuille_errors(n, Relaxation.mrt(tau), u_max)[0]


def steady_drag(d: int, tau: float = 1.0, boundary: str = "bounce_back"):
    """(drag (2,), body force g N_fluid, mu U, c) of a fixed disk (d nodes, gap one node)
    centred in a 4d periodic box under a body force, in steady state (lattice units; U the
    superficial velocity, c the solid fraction of the hydrodynamic disk): 20 relaxation times
    of :func:`simulator.studies.square_array.steady_flow` (what 10 left of the transient:
    docs/records/square-array.md)."""
    L = 4 * d
    r_h = d / 2 - 1.0
    flow = square_array.steady_flow(L, (L / 2, L / 2), r_h, boundary, tau, relax_times=20.0,
                                    start_steps=0)
    return flow["drag"], flow["body"], flow["mu_u"], drag_solid_fraction(d)


def drag_solid_fraction(d: int) -> float:
    """The solid fraction of the drag benchmark's cell at d/dx = d."""
    return float(np.pi * (d / 2 - 1.0) ** 2 / (4 * d) ** 2)


def drag_precision(d: int) -> float:
    """The reference's relative precision at the drag benchmark's solid fraction."""
    return square_array.sangani_acrivos_precision(drag_solid_fraction(d))


def drag(d: int, tau: float = 1.0, boundary: str = "bounce_back") -> float:
    """Relative error of the drag coefficient F / (mu U) / (1 - c) of :func:`steady_drag`
    against Sangani & Acrivos, with the grain ``boundary``."""
    force, _, mu_u, c = steady_drag(d, tau, boundary)
    return float(abs(force[0] / mu_u / (1 - c) / sangani_acrivos(c) - 1))


BENCHMARKS = {"taylor_green": taylor_green, "poiseuille": poiseuille, "drag": drag,
              "drag_interpolated": partial(drag, boundary="interpolated")}
#: relative precision of each benchmark's reference at a level (absent: an exact reference)
PRECISION = {"drag": drag_precision, "drag_interpolated": drag_precision}


def resolved(errors, precision=None) -> np.ndarray:
    """Per level: the error lies above round-off and above twice the reference's relative
    ``precision`` (per level; default none), so that it measures the method, not the
    reference."""
    errors = np.asarray(errors, float)
    floor = np.zeros_like(errors) if precision is None else 2.0 * np.asarray(precision, float)
    return (errors > ROUND_OFF) & (errors > floor)


def observed_order(levels, errors, precision=None) -> float:
    """Slope of log(error) against log(level) with the sign of an order, over the levels whose
    error exceeds twice ``precision`` (per level; default none) and round-off (NaN with fewer
    than two such levels)."""
    levels, errors = np.asarray(levels, float), np.asarray(errors, float)
    ok = resolved(errors, precision)
    if ok.sum() < 2:
        return float("nan")
    return float(-np.polyfit(np.log(levels[ok]), np.log(errors[ok]), 1)[0])


def run_benchmark(name: str, levels=None, progress=None) -> list[dict]:
    """[{benchmark, level, error, reference_precision, wall_time_s}] for each level (after a
    compiling warm-up)."""
    fn = BENCHMARKS[name]
    levels = LEVELS[name] if levels is None else levels
    fn(min(levels))  # compile (and warm the cache) outside the timed runs
    rows = []
    for level in levels:
        t0 = time.perf_counter()
        err = fn(level)
        wall = time.perf_counter() - t0
        if not math.isfinite(err):
            raise FloatingPointError(f"{name} at level {level}: error is {err}")
        precision = PRECISION[name](level) if name in PRECISION else 0.0
        rows.append(dict(benchmark=name, level=int(level), error=err,
                         reference_precision=precision, wall_time_s=wall))
        if progress:
            progress(f"{name} level {level}: error {err:.3e} in {wall:.2f} s")
    return rows
