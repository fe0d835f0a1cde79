"""Run, check, compare and benchmark the 2D LBM-DEM simulator of immersed granular flows.

``python -m simulator run | check | movie | compare | bench``. Each benchmark lives in its own module of
:mod:`simulator.bench` exposing ``add_arguments(parser)`` and ``run(args) -> dict``; the dict is
printed as JSON.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import sys
import time
from pathlib import Path

import simulator
from simulator.analysis import pictures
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
EXIT_CODES = ("exit status: 0 done; 2 refused (nothing ran: the message names the key or bound and "
              "the fix); 3 stopped by a run-time guard (the message names the step and the "
              "quantity; a shear cell keeps its record so far in failure.json)")


def run_scene(scene_file: str, out_dir: str, threads: int = 1, resume: bool = False,
              checkpoint_every_s: float | None = None):
    """Validate and run one scene file; raises REFUSED or FAILED exceptions (see above)."""
    use_threads(threads)
    scene, config = load_scene(scene_file)
    return scene.start(config, out_dir, resume=resume, checkpoint_every_s=checkpoint_every_s)


def summary_line(record: dict, out_dir) -> str:
    """One line that says how a run ended: the case, whether it is steady, mu, Phi, I, Iv
    (those the scene measures), the wall time and where the outputs are."""
    summary = record.get("summary", {})
    name = record.get("case") or record.get("config", {}).get("case", "run")
    parts = [f"done: {name}"]
    if "steady" in summary:
        parts.append("steady" if summary["steady"] else "not steady")
    for key, label, digits in (("mu", "mu", 4), ("phi", "Phi", 4), ("I", "I", 3), ("Iv", "Iv", 3)):
        if key in summary:
            parts.append(f"{label} {summary[key]:.{digits}g}")
    parts.append(f"{record.get('wall_time', float('nan')):.1f} s")
    return ", ".join(parts) + f"; outputs in {out_dir}"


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
    formatter = argparse.ArgumentDefaultsHelpFormatter
    parser = argparse.ArgumentParser(prog="python -m simulator", description=__doc__.splitlines()[0],
                                     epilog=EXIT_CODES, formatter_class=formatter)
    parser.add_argument("--version", action="version", version=f"%(prog)s {simulator.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene file (YAML with a top-level 'scene:' kind)",
                         description="Run a scene file and write its outputs to --out; progress "
                         "on standard error, a summary line at the end.", epilog=EXIT_CODES,
                         formatter_class=formatter)
    run.add_argument("scene_file", help="YAML scene file (examples: config/examples/)")
    run.add_argument("--out", required=True, help="output folder (timeseries.nc, steady.nc, ...)")
    run.add_argument("--threads", type=int, default=1, help="Numba threads")
    run.add_argument("--resume", action="store_true",
                     help="continue a killed run from its last checkpoint in --out")
    run.add_argument("--checkpoint-every", type=float, default=None, metavar="SECONDS",
                     help="seconds between checkpoints of a scene that writes them (none: the "
                     "scene's, 180 for the shear cell; 0: after every sample)")
    run.add_argument("--json", action="store_true",
                     help="print the run record (what run.json holds) as one JSON line at the end")
    check = sub.add_parser("check", help="print lattice mapping, stability margins and cost of a "
                           "scene file, or its refusal, without running", epilog=EXIT_CODES,
                           formatter_class=formatter)
    check.add_argument("scene_file", help="YAML scene file")
    check.add_argument("--json", action="store_true",
                       help="print the plan as JSON (for the scenes that give one as numbers)")
    movie = sub.add_parser("movie", help="an animated GIF of a shear-cell run's snapshots (run "
                           "it with run: {snapshot_strain: S})", formatter_class=formatter)
    movie.add_argument("case_dir", help="the run's output folder (with snapshots/)")
    movie.add_argument("--out", default=None, help="the GIF (none: CASE_DIR/movie.gif)")
    movie.add_argument("--fps", type=int, default=4, help="frames per second")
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
            record = run_scene(args.scene_file, args.out, threads=args.threads,
                               resume=args.resume, checkpoint_every_s=args.checkpoint_every)
        except REFUSED as err:
            print(f"refused: {err}", file=sys.stderr)
            return EXIT_REFUSED
        except FAILED as err:
            print(f"failed: {err}", file=sys.stderr)
            return EXIT_FAILED
        print(summary_line(record, args.out), file=sys.stderr)
        if args.json:
            print(json.dumps(record, default=float))
        return 0
    if args.command == "check":
        try:
            scene, config = load_scene(args.scene_file)
            if args.json:
                if scene.plan is None:
                    raise ConfigError(f"scene {scene.name!r} gives its plan as text only; run "
                                      "check without --json")
                print(json.dumps(scene.plan(config), default=float))
            else:
                print(scene.check(config))
        except (ConfigError, ValueError) as err:  # StabilityError is a ValueError
            print(f"refused: {err}", file=sys.stderr)
            return EXIT_REFUSED
        return 0
    if args.command == "movie":
        try:
            path = pictures.movie(args.case_dir, args.out or Path(args.case_dir) / "movie.gif",
                                  fps=args.fps)
        except FileNotFoundError as err:
            print(f"refused: {err}", file=sys.stderr)
            return EXIT_REFUSED
        print(f"wrote {path}", file=sys.stderr)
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
