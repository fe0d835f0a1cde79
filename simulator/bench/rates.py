"""``bench rates``: the update rates ``python -m simulator check`` estimates a run's cost from,
measured on this machine by the other benchmarks, and written where :mod:`simulator.scenes.cost`
reads them (``--write simulator/scenes/rates.json``).

One thread, medians of ``--reps`` repetitions each:

- ``fluid``: ``bench lbm`` at 1024 x 1024 (the pure MRT step out of cache, as a run's lattice);
- ``coupled``: ``bench coupled`` at the campaign's lattice (80 x 220 nodes, d/dx = 8) and at
  d/dx = 32 on a cell twice as long and high (640 x 1760 nodes, 1062 grains: the paper's
  lattice is 680 x 2848, and at that size the populations live in memory, not in the caches,
  which makes each node dearer): the step's time at two resolutions; at d/dx = 8 with both
  grain boundaries (``--boundary both``): ``interpolated_cost``, the interpolated step's time
  over the staircase's;
- ``coupled_fixed``: ``bench coupled`` on a scene of a few grains on 16 x 40 nodes: the part of a
  step that does not grow with the lattice (kernel calls, Python), subtracted from the two above
  to give their time per node;
- ``dem``: ``bench dem`` (400 grains): free grain-steps per second.

The whole set runs ``--rounds`` times (3: a shared machine drifts by tens of percent within a
minute); each figure is the median over the rounds (the coupled rates from the median step
times), and ``rounds`` keeps every round's figures. Each entry keeps the command that measured
it, so that the file says where every rate comes from; ``version`` and ``measured_utc`` say
when. ``--quick`` shrinks every scene (for the test of this command: the rates it writes are
not a machine's).
"""
from __future__ import annotations

import argparse
import datetime
import json
import platform
import shlex
from pathlib import Path

import numpy as np

from simulator import __version__
from simulator.bench import coupled, dem, lbm

#: the benchmark modules, by the name ``bench`` gives them
MODULES = {"lbm": lbm, "coupled": coupled, "dem": dem}
#: (benchmark, its arguments) of each rate; the quick ones only for tests
FULL = {
    "fluid": ("lbm", "--nx 1024 --ny 1024 --threads 1 --reps {reps} --seconds 0.5"),
    "coupled_8": ("coupled", "--nx 80 --ny 220 --steps 300 --threads 1 --reps {reps} "
                             "--d-over-dx 8 --boundary both"),
    "coupled_32": ("coupled", "--nx 160 --ny 440 --steps 20 --threads 1 --reps {reps} "
                              "--d-over-dx 32"),
    "coupled_fixed": ("coupled", "--nx 16 --ny 40 --steps 1000 --threads 1 --reps {reps} "
                                 "--d-over-dx 8"),
    "dem": ("dem", "--grains 400 --steps 20000 --threads 1 --repeat {reps}"),
}
QUICK = {
    "fluid": ("lbm", "--nx 64 --ny 64 --threads 1 --reps {reps} --seconds 0.01"),
    "coupled_8": ("coupled", "--nx 40 --ny 60 --steps 5 --threads 1 --reps {reps} "
                             "--d-over-dx 8 --boundary both"),
    "coupled_32": ("coupled", "--nx 40 --ny 60 --steps 5 --threads 1 --reps {reps} "
                              "--d-over-dx 12"),
    "coupled_fixed": ("coupled", "--nx 16 --ny 40 --steps 5 --threads 1 --reps {reps} "
                                 "--d-over-dx 8"),
    "dem": ("dem", "--grains 50 --steps 200 --threads 1 --repeat {reps}"),
}


def add_arguments(p):
    p.add_argument("--reps", type=int, default=5, help="repetitions of each benchmark (>= 5)")
    p.add_argument("--rounds", type=int, default=3,
                   help="runs of the whole set (odd); each figure is its median over them")
    p.add_argument("--write", default=None,
                   help="write the rates there too (check reads simulator/scenes/rates.json)")
    p.add_argument("--quick", action="store_true",
                   help="tiny scenes, for testing this command (not a machine's rates)")


def _measure(name: str, argv: str) -> tuple[dict, str]:
    """Benchmark ``name`` on ``argv`` parsed by its own options; (its result, the command)."""
    module = MODULES[name]
    parser = argparse.ArgumentParser(prog=f"bench {name}")
    module.add_arguments(parser)
    result = module.run(parser.parse_args(shlex.split(argv)))
    return result, f"python -m simulator bench {name} {argv} --json"


def _coupled_step_s(result: dict) -> float:
    return result["nx"] * result["ny"] / (result["coupled_mlups"] * 1e6)


def _round(plan: dict, reps: int) -> tuple[dict, dict]:
    """One run of every benchmark of ``plan``: (its figures, each figure's command)."""
    measured = {key: _measure(name, argv.format(reps=reps)) for key, (name, argv) in plan.items()}
    figures = {"fluid_mlups": measured["fluid"][0]["mlups"],
               "coupled_step_fixed_s": _coupled_step_s(measured["coupled_fixed"][0]),
               "interpolated_cost": measured["coupled_8"][0]["cost_interpolated"],
               "particle_steps_per_s": measured["dem"][0]["particle_steps_per_s"]}
    commands = {"fluid_mlups": measured["fluid"][1],
                "coupled_step_fixed_s": measured["coupled_fixed"][1],
                "interpolated_cost": measured["coupled_8"][1],
                "particle_steps_per_s": measured["dem"][1]}
    for key in ("coupled_8", "coupled_32"):
        r, cmd = measured[key]
        figures[key] = {"d_over_dx": r["d_over_dx"], "step_s": _coupled_step_s(r),
                        "nodes": r["nx"] * r["ny"], "grains": r["grains"]}
        commands[key] = cmd
    return figures, commands


def run(args) -> dict:
    if args.reps < 5:
        raise SystemExit(f"--reps={args.reps}: a median needs at least 5 repetitions")
    if args.rounds < 1 or args.rounds % 2 == 0:
        raise SystemExit(f"--rounds={args.rounds}: give an odd number >= 1 (for the median)")
    plan = QUICK if args.quick else FULL
    rounds = []
    for _ in range(args.rounds):
        figures, commands = _round(plan, args.reps)
        rounds.append(figures)

    def median(key, inner=None):
        return float(np.median([r[key] if inner is None else r[key][inner] for r in rounds]))

    fixed_s = median("coupled_step_fixed_s")
    points = []
    for key in ("coupled_8", "coupled_32"):
        step_s, nodes = median(key, "step_s"), rounds[0][key]["nodes"]
        if not step_s > fixed_s:
            raise SystemExit(f"{key}: its step ({step_s:.3g} s) is no longer than the fixed cost "
                             f"({fixed_s:.3g} s) of the small scene: rerun on a quieter machine")
        points.append({"d_over_dx": rounds[0][key]["d_over_dx"],
                       "mlups": nodes / (step_s - fixed_s) / 1e6, "step_s": step_s,
                       "nodes": nodes, "grains": rounds[0][key]["grains"],
                       "command": commands[key]})
    rates = {
        "benchmark": "rates", "version": __version__, "quick": bool(args.quick),
        "measured_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ"),
        "cpu": platform.processor() or platform.machine(), "threads": 1,
        **{key: {"value": median(key), "command": commands[key]}
           for key in ("fluid_mlups", "coupled_step_fixed_s", "interpolated_cost",
                       "particle_steps_per_s")},
        "coupled_mlups": points,
        "rounds": rounds,
    }
    if args.write:
        Path(args.write).write_text(json.dumps(rates, indent=2) + "\n")
    return rates
