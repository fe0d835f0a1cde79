"""``bench rates``: the update rates ``python -m simulator check`` estimates a run's cost from,
measured on this machine by the other benchmarks, and written where :mod:`simulator.scenes.cost`
reads them (``--write simulator/scenes/rates.json``).

One thread, medians of ``--reps`` repetitions each:

- ``fluid``: ``bench lbm`` at 1024 x 1024 (the pure MRT step out of cache, as a run's lattice);
- ``coupled``: ``bench coupled`` at the campaign's lattice (80 x 220 nodes, d/dx = 8) and on
  the same scene at d/dx = 32 (320 x 880): the step's time at two resolutions;
- ``coupled_fixed``: ``bench coupled`` on a scene of a few grains on 16 x 40 nodes: the part of a
  step that does not grow with the lattice (kernel calls, Python), subtracted from the two above
  to give their time per node;
- ``dem``: ``bench dem`` (400 grains): free grain-steps per second.

Each entry keeps the command that measured it, so that the file says where every rate comes
from; ``version`` and ``measured_utc`` say when. ``--quick`` shrinks every scene (for the test of
this command: the rates it writes are not a machine's).
"""
from __future__ import annotations

import argparse
import datetime
import json
import platform
import shlex
from pathlib import Path

from simulator import __version__
from simulator.bench import coupled, dem, lbm

#: (benchmark module, its name, its arguments) of each rate; the quick ones only for tests
FULL = {
    "fluid": (lbm, "lbm", "--nx 1024 --ny 1024 --threads 1 --reps {reps} --seconds 0.5"),
    "coupled_8": (coupled, "coupled",
                  "--nx 80 --ny 220 --steps 300 --threads 1 --reps {reps} --d-over-dx 8"),
    "coupled_32": (coupled, "coupled",
                   "--nx 80 --ny 220 --steps 30 --threads 1 --reps {reps} --d-over-dx 32"),
    "coupled_fixed": (coupled, "coupled",
                      "--nx 16 --ny 40 --steps 1000 --threads 1 --reps {reps} --d-over-dx 8"),
    "dem": (dem, "dem", "--grains 400 --steps 20000 --threads 1 --repeat {reps}"),
}
QUICK = {
    "fluid": (lbm, "lbm", "--nx 64 --ny 64 --threads 1 --reps {reps} --seconds 0.01"),
    "coupled_8": (coupled, "coupled",
                  "--nx 40 --ny 60 --steps 5 --threads 1 --reps {reps} --d-over-dx 8"),
    "coupled_32": (coupled, "coupled",
                   "--nx 40 --ny 60 --steps 5 --threads 1 --reps {reps} --d-over-dx 12"),
    "coupled_fixed": (coupled, "coupled",
                      "--nx 16 --ny 40 --steps 5 --threads 1 --reps {reps} --d-over-dx 8"),
    "dem": (dem, "dem", "--grains 50 --steps 200 --threads 1 --repeat {reps}"),
}


def add_arguments(p):
    p.add_argument("--reps", type=int, default=5, help="repetitions of each benchmark (>= 5)")
    p.add_argument("--write", default=None,
                   help="write the rates there too (check reads simulator/scenes/rates.json)")
    p.add_argument("--quick", action="store_true",
                   help="tiny scenes, for testing this command (not a machine's rates)")


def _measure(module, name: str, argv: str) -> tuple[dict, str]:
    """``module.run`` on ``argv`` parsed by the module's own options; (its result, the command)."""
    parser = argparse.ArgumentParser(prog=f"bench {name}")
    module.add_arguments(parser)
    result = module.run(parser.parse_args(shlex.split(argv)))
    return result, f"python -m simulator bench {name} {argv} --json"


def _coupled_step_s(result: dict) -> float:
    return result["nx"] * result["ny"] / (result["coupled_mlups"] * 1e6)


def run(args) -> dict:
    if args.reps < 5:
        raise SystemExit(f"--reps={args.reps}: a median needs at least 5 repetitions")
    plan = QUICK if args.quick else FULL
    measured = {key: _measure(module, name, argv.format(reps=args.reps))
                for key, (module, name, argv) in plan.items()}
    fluid, fluid_cmd = measured["fluid"]
    fixed, fixed_cmd = measured["coupled_fixed"]
    fixed_s = _coupled_step_s(fixed)
    points = []
    for key in ("coupled_8", "coupled_32"):
        r, cmd = measured[key]
        nodes = r["nx"] * r["ny"]
        per_node_s = (_coupled_step_s(r) - fixed_s) / nodes
        if not per_node_s > 0:
            raise SystemExit(f"{key}: its step ({_coupled_step_s(r):.3g} s) is no longer than the "
                             f"fixed cost ({fixed_s:.3g} s) of the small scene: rerun on a "
                             "quieter machine")
        points.append({"d_over_dx": r["d_over_dx"], "mlups": 1e-6 / per_node_s,
                       "step_s": _coupled_step_s(r), "nodes": nodes, "grains": r["grains"],
                       "command": cmd})
    grains, dem_cmd = measured["dem"]
    rates = {
        "benchmark": "rates", "version": __version__, "quick": bool(args.quick),
        "measured_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ"),
        "cpu": platform.processor() or platform.machine(), "threads": 1,
        "fluid_mlups": {"value": fluid["mlups"], "command": fluid_cmd},
        "coupled_step_fixed_s": {"value": fixed_s, "command": fixed_cmd},
        "coupled_mlups": points,
        "particle_steps_per_s": {"value": grains["particle_steps_per_s"], "command": dem_cmd},
    }
    if args.write:
        Path(args.write).write_text(json.dumps(rates, indent=2) + "\n")
    return rates
