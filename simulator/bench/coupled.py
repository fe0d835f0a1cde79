"""``bench coupled``: the coupled LBM-DEM step against the pure MRT step on the same lattice.

A walled 256 x 320 box (x periodic) packed at Phi ~ 0.8 with ~1300 disks of d/dx = 8 on a
triangular lattice (spacing s with Phi = 2 pi R^2 / (sqrt(3) s^2)), the first and last rows
glued in place (they keep the free grains off the lattice walls), slightly agitated so that
contacts open and close, in fluid at rest. The lattice is the campaign's: d = 2.5 mm,
rho_s = 2600, nu = 1e-5 m2/s, fastest fluid speed 0.28 m/s (gamma_dot H at the top of the
campaign) through :func:`simulator.units.fluid_lattice`; the DEM sub-cycle comes from the
contact duration (kn = 1e5 N/m2 = 1000 sigma_s) via :func:`simulator.coupling.step.build`.

Reports medians over ``--reps`` repetitions (after a warm-up that compiles) of

- ``coupled_mlups``: lattice nodes x coupled steps per second, DEM sub-steps, moving the grains,
  refill and exchange included;
- ``fluid_mlups``: the same lattice and boundaries with no grains (pure MRT step);
- ``ratio`` = coupled / fluid (target >= 0.67: coupling + DEM cost <= 50 % on top),
- ``path``: ``fused`` (the coupled step's default) or ``link`` (``--path link``, the link-list
  reference of :mod:`simulator.coupling.exchange`),

measured interleaved in the same run so that machine noise hits both alike.
"""
from __future__ import annotations

import math
import time

import numpy as np

from simulator import units
from simulator.bench.common import FluidSteps, prepare
from simulator.coupling import step as coupled
from simulator.dem import contacts as ct
from simulator.dem.particles import BOTTOM, FREE, make_particles
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.solver import Fluid, FluidState

D_SI, D_OVER_DX, RHO_S, RHO_F, NU, U_MAX, KN = 2.5e-3, 8.0, 2600.0, 1000.0, 1e-5, 0.28, 1e5


def add_arguments(p):
    p.add_argument("--nx", type=int, default=256, help="lattice width (nodes)")
    p.add_argument("--ny", type=int, default=320, help="lattice height (nodes)")
    p.add_argument("--phi", type=float, default=0.8, help="packing fraction of the grain layer")
    p.add_argument("--threads", type=int, default=1, help="Numba threads")
    p.add_argument("--reps", type=int, default=5, help="timed repetitions of each (>= 5)")
    p.add_argument("--steps", type=int, default=20, help="coupled steps per repetition")
    p.add_argument("--path", choices=("fused", "link"), default="fused",
                   help="grain boundary: found from the owner map in the fused step (default) "
                        "or the link-list reference (same results to round-off)")


def packing(nx: int, ny: int, phi: float, r_lu: float, rng):
    """(centres (lattice units), row index) of disks of radius r_lu on a triangular lattice at
    Phi, periodic in x (an integer number of columns), rows filling the height with a margin at
    the walls."""
    s = r_lu * math.sqrt(2 * math.pi / (math.sqrt(3) * phi))
    cols = int(nx // s)
    s_x = nx / cols  # stretch slightly so the rows close periodically
    h = s * math.sqrt(3) / 2
    rows = int((ny - 2 * r_lu - 2) // h) + 1
    pos = [((i + 0.5 * (j % 2)) * s_x + 0.25, r_lu + 1.0 + j * h)
           for j in range(rows) for i in range(cols)]
    row = np.repeat(np.arange(rows), cols)
    return np.array(pos) + 0.05 * rng.standard_normal((len(pos), 2)), row


def lattice(nu_si: float = NU) -> units.FluidLattice:
    """The scene's lattice; its dt is set by U_MAX, so tau - 1/2 is proportional to nu_si."""
    return units.fluid_lattice(d_si=D_SI, d_over_dx=D_OVER_DX, nu_si=nu_si, rho_si=RHO_F,
                               u_max_si=U_MAX)


def build(nx: int, ny: int, phi: float, fused: bool = True, nu_si: float = NU):
    lat = lattice(nu_si)
    u = lat.units
    rng = np.random.default_rng(0)
    r_lu = D_OVER_DX / 2
    pos, row = packing(nx, ny, phi, r_lu, rng)
    vel = 0.005 * rng.standard_normal(pos.shape) * u.dx_si / u.dt_si  # agitation, Mach 0.01
    # The first and last rows are glued in place: the DEM has no walls of its own here, and a
    # free grain that drifted into a lattice wall was pulled on through it (80 x 220 blew up
    # after 580 steps before they were glued).
    kind = np.where((row == 0) | (row == row.max()), BOTTOM, FREE)
    vel[kind != FREE] = 0.0
    p = make_particles(pos * u.dx_si, np.full(len(pos), r_lu * u.dx_si), RHO_S, kind=kind, vel=vel)
    law = ct.law_table(ct.PairLaw(KN, 0.5, 0.4))
    fluid = Fluid(Relaxation.mrt(lat.tau), make_boundaries("walls"))
    c, s = coupled.build(fluid, FluidState.uniform(ny, nx), u, p, law, gap_lu=1.0, fused=fused)
    return lat, fluid, c, s, pos


def _rate(fn, nodes, steps):
    t0 = time.perf_counter()
    fn(steps)
    return nodes * steps / (time.perf_counter() - t0) / 1e6


def run(args) -> dict:
    prepare(args.reps, args.threads)
    lat, fluid, c, s, pos = build(args.nx, args.ny, args.phi, args.path == "fused")
    fluid_steps = FluidSteps(fluid, FluidState.uniform(args.ny, args.nx))
    cstate = [s]

    def coupled_steps(n):
        cstate[0] = coupled.advance(c, cstate[0], n)

    nodes = args.nx * args.ny
    fluid_steps(4)
    coupled_steps(2)  # warm-up: compiles (or loads the cache)
    fluid_per = max(4, int(args.steps * 4))  # the fluid step alone is a few times faster
    f_rates, c_rates = [], []
    for _ in range(args.reps):  # interleaved: noise hits both alike
        f_rates.append(_rate(fluid_steps, nodes, fluid_per))
        c_rates.append(_rate(coupled_steps, nodes, args.steps))
    fm, cm = float(np.median(f_rates)), float(np.median(c_rates))
    area = math.pi * (D_OVER_DX / 2) ** 2 * len(pos)
    return {"benchmark": "coupled", "nx": args.nx, "ny": args.ny, "grains": int(len(pos)),
            "free_grains": int(np.count_nonzero(s.dem.particles.kind == FREE)),
            "phi_layer": float(args.phi), "phi_box": float(area / nodes), "d_over_dx": D_OVER_DX,
            "tau": lat.tau, "n_sub": c.n_sub, "threads": args.threads, "reps": args.reps,
            "path": args.path,
            "coupled_mlups": cm, "fluid_mlups": fm, "ratio": cm / fm,
            "coupled_mlups_all": c_rates, "fluid_mlups_all": f_rates,
            "contacts_seen": bool(np.abs(cstate[0].dem.particles.force).max() > 0)}
