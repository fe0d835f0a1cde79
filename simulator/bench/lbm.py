"""``bench lbm``: MLUPS of the MRT step beside a STREAM-triad roofline measured in the same run.

Reports the median over ``--reps`` repetitions (after a warm-up that also compiles) of

- ``mlups``: the whole fluid step (halo fill for periodic boundaries + fused stream-collide),
- ``kernel_mlups``: the fused kernel alone, the same work lbmpy's benchmark times,

and ``roofline_mlups = triad_gbs / bytes_per_node``, with 144 bytes per node (9 doubles read,
9 written; STREAM convention, no write-allocate). A lattice that fits in cache (256 x 320 is
12 MB for both buffers) can run above this memory roofline.
"""
from __future__ import annotations

import time

import numpy as np

from simulator.bench.common import FluidSteps, prepare
from simulator.bench.roofline import triad_gbs
from simulator.lbm.collision import Relaxation
from simulator.lbm.solver import Fluid, FluidState
from simulator.lbm.stream import stream_collide

BYTES_PER_NODE = 2 * 9 * 8


def add_arguments(p):
    p.add_argument("--nx", type=int, default=1024, help="lattice width (nodes)")
    p.add_argument("--ny", type=int, default=1024, help="lattice height (nodes)")
    p.add_argument("--threads", type=int, default=1, help="Numba threads")
    p.add_argument("--reps", type=int, default=7, help="timed repetitions (>= 5)")
    p.add_argument("--seconds", type=float, default=0.3, help="target duration of one repetition")


def _median_mlups(fn, nodes, reps, seconds):
    fn(2)  # warm-up and compilation
    t0 = time.perf_counter()
    fn(4)
    per_step = (time.perf_counter() - t0) / 4
    steps = max(2, int(seconds / per_step) // 2 * 2)
    rates = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn(steps)
        rates.append(nodes * steps / (time.perf_counter() - t0) / 1e6)
    return float(np.median(rates)), float(np.max(rates))


def run(args) -> dict:
    if args.nx < 2 or args.ny < 2:
        raise SystemExit(f"--nx and --ny must be >= 2 (got {args.nx} x {args.ny})")
    prepare(args.reps, args.threads)
    rng = np.random.default_rng(0)
    shape = (args.ny, args.nx)
    state = FluidState.at_equilibrium(1 + 1e-3 * rng.standard_normal(shape), 1e-2 * rng.standard_normal(shape),
                                      1e-2 * rng.standard_normal(shape))
    fluid = Fluid(Relaxation.mrt(0.8))
    full_steps = FluidSteps(fluid, state)

    r = fluid.relaxation
    a, b, nx = state.f, state.f_next, state.nx

    def kernel_steps(n):
        for _ in range(n // 2):
            stream_collide(a, b, nx, r.s_e, r.s_eps, r.s_q, r.s_nu, 0.0, 0.0)
            stream_collide(b, a, nx, r.s_e, r.s_eps, r.s_q, r.s_nu, 0.0, 0.0)

    nodes = args.nx * args.ny
    mlups, mlups_best = _median_mlups(full_steps, nodes, args.reps, args.seconds)
    kernel, kernel_best = _median_mlups(kernel_steps, nodes, args.reps, args.seconds)
    bw = triad_gbs()
    if not np.isfinite(full_steps.state.f).all():
        raise SystemExit("benchmark state became non-finite: the timing would be meaningless")
    return {
        "benchmark": "lbm", "collision": "MRT (D2Q9, paper basis, Lambda=3/16)", "tau": 0.8,
        "nx": args.nx, "ny": args.ny, "threads": args.threads, "reps": args.reps,
        "mlups": round(mlups, 2), "mlups_best": round(mlups_best, 2),
        "kernel_mlups": round(kernel, 2), "kernel_mlups_best": round(kernel_best, 2),
        "triad_gbs": round(bw, 2), "bytes_per_node": BYTES_PER_NODE,
        "roofline_mlups": round(bw * 1e3 / BYTES_PER_NODE, 2),
        "fraction_of_roofline": round(kernel / (bw * 1e3 / BYTES_PER_NODE), 3),
    }
