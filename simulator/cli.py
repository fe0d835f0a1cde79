"""Command line: ``python -m simulator run | check | bench | compare``.

Each benchmark lives in its own module of :mod:`simulator.bench` exposing
``add_arguments(parser)`` and ``run(args) -> dict``; the dict is printed as JSON.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import sys
import time
from pathlib import Path

from simulator.analysis.compare import compare_campaigns
from simulator.config import ConfigError
from simulator.coupling.step import GUARD_ERRORS
from simulator.io import write_json
from simulator.runner import CheckpointError
from simulator.scenes import load_scene
from simulator.threads import use_threads
from simulator.units import StabilityError

# name -> module; a module is imported only when its benchmark is asked for, so that
# ``bench lbm`` never compiles the DEM kernels and vice versa.
BENCHMARKS = {
    "lbm": "simulator.bench.lbm",
    "dem": "simulator.bench.dem",
    "coupled": "simulator.bench.coupled",
}


# Refused: nothing ran, the input must change. Failed: the run started and was stopped by a
# monitor. Anything else is a bug and propagates with its traceback.
REFUSED = (ConfigError, StabilityError, CheckpointError)
FAILED = GUARD_ERRORS
EXIT_REFUSED, EXIT_FAILED = 2, 3


def run_scene(scene_file: str, out_dir: str, threads: int = 1, resume: bool = False,
              checkpoint_every_s: float | None = None):
    """Validate and run one scene file; raises REFUSED or FAILED exceptions (see above)."""
    use_threads(threads)
    scene, config = load_scene(scene_file)
    return scene.start(config, out_dir, resume=resume, checkpoint_every_s=checkpoint_every_s)


def simulate_job(case_file: str, out_dir: str, status_path: str, log_path: str, threads: int = 1) -> dict:
    """One campaign job: run a case, record its outcome in ``status_path`` (JSON), log to a file.

    A refused or failed case is a result of the campaign, not a crash of it: its status
    (``refused`` or ``failed``), message and log path are written and the job succeeds, so the
    other cases and the report go on (the report lists it). A bug still raises.
    """
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with open(log_path, "w") as log, contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        try:
            run_scene(case_file, out_dir, threads=threads)
            status, message = "ok", ""
        except REFUSED as err:
            status, message = "refused", str(err)
        except FAILED as err:
            status, message = "failed", str(err)
        print(f"status: {status} {message}".rstrip(), file=log)
    record = {"case": Path(out_dir).name, "status": status, "message": message,
              "log": str(log_path), "wall_time": time.perf_counter() - t0}
    write_json(record, status_path)
    return record


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m simulator", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene file (YAML with a top-level 'scene:' kind)")
    run.add_argument("scene_file", help="YAML scene file")
    run.add_argument("--out", required=True, help="output folder (timeseries.nc, steady.nc, ...)")
    run.add_argument("--threads", type=int, default=1, help="Numba threads (default 1)")
    run.add_argument("--resume", action="store_true",
                     help="continue a killed run from its last checkpoint in --out")
    run.add_argument("--checkpoint-every", type=float, default=None, metavar="SECONDS",
                     help="seconds between checkpoints of a scene that writes them (default: "
                     "the scene's, 180 for the shear cell; 0: after every sample)")
    check = sub.add_parser("check", help="print lattice mapping, stability margins and cost of a "
                           "scene file, or its refusal, without running")
    check.add_argument("scene_file", help="YAML scene file")
    compare = sub.add_parser("compare", help="alpha_v of campaigns run with different settings "
                             "(e.g. gap_d), on their own and on their common fitted cases; prints JSON")
    compare.add_argument("results", nargs="+", help="results folders, each with a campaign.nc")
    bench = sub.add_parser("bench", help="measure throughput; prints JSON")
    bench_sub = bench.add_subparsers(dest="benchmark", required=True)
    for name, module_name in BENCHMARKS.items():
        p = bench_sub.add_parser(name, help=f"benchmark {name}")
        p.set_defaults(_module=module_name)
        p.add_argument("--json", action="store_true", help="print only the JSON line")
        # The module adds its own options lazily: import is cheap, compilation happens in run().
        importlib.import_module(module_name).add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _build_parser().parse_args(argv)
    if args.command == "run":
        try:
            run_scene(args.scene_file, args.out, threads=args.threads, resume=args.resume,
                      checkpoint_every_s=args.checkpoint_every)
        except REFUSED as err:
            print(f"refused: {err}", file=sys.stderr)
            return EXIT_REFUSED
        except FAILED as err:
            print(f"failed: {err}", file=sys.stderr)
            return EXIT_FAILED
        return 0
    if args.command == "check":
        try:
            scene, config = load_scene(args.scene_file)
            print(scene.check(config))
        except (ConfigError, ValueError) as err:  # StabilityError is a ValueError
            print(f"refused: {err}", file=sys.stderr)
            return 2
        return 0
    if args.command == "compare":
        try:
            print(json.dumps(compare_campaigns(args.results), indent=2))
        except (ValueError, FileNotFoundError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        return 0
    if args.command == "bench":
        result = importlib.import_module(args._module).run(args)
        if args.json:
            print(json.dumps(result))
        else:
            print(json.dumps(result, indent=2))
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
