"""DEM throughput on a dense sheared packing: ``python -m simulator bench dem --grains N``.

The packing is prepared as in the dry-shear scene (compaction under sigma_s), sheared at
I ~ 1e-2 for a warm-up, then ``--steps`` steps are timed ``--repeat`` times; the median is
reported. particle_steps_per_s counts free grains (the glued wall grains are not integrated).
``--kt-ratio`` sets the tangential spring (default: the scene's, on; 0 measures the law A10 alone,
the cost of the contact history is the difference).
The kernels are serial; ``--threads`` sets Numba's thread count and is recorded, so a parallel
kernel added later is measured the same way.
"""
from __future__ import annotations

import platform
import statistics
import time

from simulator.bench.common import set_threads
from simulator.dem.integrate import advance
from simulator.scenes.dry_shear import Config, build


def add_arguments(parser) -> None:
    parser.add_argument("--grains", type=int, default=400, help="free grains (default 400)")
    parser.add_argument("--threads", type=int, default=1, help="Numba threads (default 1)")
    parser.add_argument("--steps", type=int, default=20000, help="steps per repetition")
    parser.add_argument("--repeat", type=int, default=5, help="repetitions (median reported)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--kt-ratio", type=float, default=None,
                        help="tangential spring kt/kn (default: the dry-shear scene's; 0: A10)")


def run(args) -> dict:
    set_threads(args.threads)
    aspect = 20.0 / 400 ** 0.5  # cell length / sqrt(N): the 400-grain cell is 20 d long
    spring = {} if args.kt_ratio is None else {"kt_ratio": args.kt_ratio}
    cfg = Config(n_grains=args.grains, length_x_d=aspect * args.grains ** 0.5,
                 inertial_number=1e-2, seed=args.seed, **spring)
    t0 = time.perf_counter()
    cell, s, compaction_steps = build(cfg)
    prep = time.perf_counter() - t0
    p = s.particles
    gap = s.wall.y - cell.y_bottom
    s.wall.set_velocity_x(cfg.inertial_number * gap * (cfg.sigma_s / cfg.rho_s) ** 0.5
                          / cfg.d_mean)
    s = advance(s, args.steps)  # warm-up: the shear flow develops, caches are hot
    n_free = int(p.free.sum())
    rates = []
    builds0 = int(s.neighbours.builds[0])
    for _ in range(args.repeat):
        t = time.perf_counter()
        s = advance(s, args.steps)
        rates.append(n_free * args.steps / (time.perf_counter() - t))
    rebuild_every = args.repeat * args.steps / max(int(s.neighbours.builds[0]) - builds0, 1)
    return {
        "benchmark": "dem",
        "grains": n_free,
        "grains_total": p.n,
        "threads": args.threads,
        "kt_ratio": cfg.kt_ratio,
        "steps": args.steps,
        "repeat": args.repeat,
        "particle_steps_per_s": statistics.median(rates),
        "particle_steps_per_s_min": min(rates),
        "particle_steps_per_s_max": max(rates),
        "listed_pairs_per_grain": 2.0 * s.neighbours.n_pairs / p.n,
        "steps_per_neighbour_build": rebuild_every,
        "dt_si": s.dt_si,
        "preparation_s": prep,
        "compaction_steps": compaction_steps,
        "cpu": platform.processor() or platform.machine(),
    }
