"""Run, check, compare and benchmark the 2D LBM-DEM simulator of immersed granular flows.

``python -m simulator run | check | movie | compare | bench``. Each benchmark lives in its own module of
:mod:`simulator.bench` exposing ``add_arguments(parser)`` and ``run(args) -> dict``; the dict is
printed as JSON.
"""
from __future__ import annotations

import argparse
import contextlib
import errno
import importlib
import json
import sys
import time
from pathlib import Path

import simulator
from simulator import interrupt, outdir
from simulator.analysis import pictures
from simulator.analysis.compare import compare_campaigns
from simulator.config import ConfigError
from simulator.coupling.step import GUARD_ERRORS
from simulator.io import write_json
from simulator.runner import CheckpointError, peek_checkpoint
from simulator.scenes import load_scene
from simulator.scenes.interface import to_stderr
from simulator.threads import use_threads
from simulator.units import StabilityError

# name -> module; a module is imported only when its benchmark is asked for, so that
# ``bench lbm`` never compiles the DEM kernels and vice versa.
BENCHMARKS = {
    "lbm": "simulator.bench.lbm",
    "dem": "simulator.bench.dem",
    "coupled": "simulator.bench.coupled",
    "rates": "simulator.bench.rates",
}


# Refused: nothing ran, the input must change. Failed: the run started and was stopped by a
# monitor. Unwritable: an output could not be written (OSError: permissions, a read-only or
# full disk). Interrupted: SIGINT or SIGTERM. Anything else is a bug and propagates with its
# traceback.
REFUSED = (ConfigError, StabilityError, CheckpointError)
FAILED = GUARD_ERRORS
EXIT_REFUSED, EXIT_FAILED, EXIT_UNWRITABLE = 2, 3, 4
EXIT_CODES = ("exit status: 0 done; 2 refused (nothing ran: the message names the key or bound and "
              "the fix); 3 stopped by a run-time guard (the message names the step and the "
              "quantity; a shear cell keeps its record so far in failure.json); 4 an output "
              "could not be written (the message names the path; a shear cell keeps its "
              "checkpoint: fix the cause, then --resume); 130 / 143 interrupted by SIGINT / "
              "SIGTERM (a shear cell writes a checkpoint first: rerun with --resume)")


def run_scene(scene_file: str, out_dir: str, threads: int = 1, resume: bool = False,
              force: bool = False, checkpoint_every_s: float | None = None, progress=to_stderr):
    """Validate and run one scene file; raises REFUSED or FAILED exceptions, OSError or
    Interrupted (see above)."""
    scene, config = load_scene(scene_file)
    return run_loaded(scene, config, out_dir, threads=threads, resume=resume, force=force,
                      checkpoint_every_s=checkpoint_every_s, progress=progress)


def run_loaded(scene, config, out_dir: str, threads: int = 1, resume: bool = False,
               force: bool = False, checkpoint_every_s: float | None = None, progress=to_stderr):
    """:func:`run_scene` of a scene file already loaded (``load_scene``)."""
    use_threads(threads)
    return scene.start(config, out_dir, resume=resume, force=force, progress=progress,
                       checkpoint_every_s=checkpoint_every_s)


def unwritable(err: OSError) -> str:
    """One line for an OSError: what failed, on which path."""
    path = f" {err.filename}" if err.filename else ""
    reason = err.strerror or str(err)
    name = errno.errorcode.get(err.errno, "") if err.errno else ""
    return f"cannot write{path}: {reason}" + (f" ({name})" if name else "")


def plan_job(scene, config, out_dir: str) -> tuple[str, str]:
    """What a workflow job does in ``out_dir``: ``"keep"`` the complete results of this very
    case and version found there (a previous attempt wrote them and was killed before its job
    ended, e.g. at a time limit), ``"resume"`` its checkpoint, or ``"start"`` over (a
    checkpoint or results of another configuration are deleted); returns (action, the line to
    log)."""
    if not scene.resumable:
        return "start", "fresh start"
    fingerprint = scene.fingerprint(config)
    if outdir.finished(out_dir, fingerprint, scene.results) is not None:
        return "keep", ("kept the complete results of this case and version already in the "
                        "folder (an earlier attempt wrote them); delete the folder to run it again")
    try:
        header = peek_checkpoint(Path(out_dir) / outdir.CHECKPOINT)
    except CheckpointError as err:
        return "start", f"fresh start ({err})"
    if header is None:
        return "start", "fresh start"
    if header["fingerprint"] == fingerprint:
        ended = ", ".join(seg.ended for seg in header["segments"])
        return "resume", (f"resuming from the checkpoint at {header['where']} (earlier attempts "
                          f"ended: {ended})")
    return "start", "fresh start (the checkpoint there belongs to another case or version)"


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
    other cases and the report go on (the report lists it). A job whose folder holds a
    checkpoint of the same case resumes it (a job killed at a time limit, then retried), one
    whose folder holds the complete results of the same case and version keeps them. An
    interrupted job (SIGINT, SIGTERM: checkpoint written) or one that cannot write its outputs
    writes no status and exits with the code of :func:`main` (130, 143, 4), so that the
    workflow engine reruns it; a bug still raises.
    """
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with open(log_path, "a") as log, contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        print(f"--- job started (simulator {simulator.__version__})", flush=True)
        try:
            with interrupt.catching():
                scene, config = load_scene(case_file)
                action, how = plan_job(scene, config, out_dir)
                print(how, flush=True)
                if action != "keep":
                    resume = action == "resume"
                    run_loaded(scene, config, out_dir, threads=threads, resume=resume,
                               force=not resume)
            status, message = "ok", ""
        except REFUSED as err:
            status, message = "refused", str(err)
        except FAILED as err:
            status, message = "failed", str(err)
        except interrupt.Interrupted as err:
            print(f"interrupted: {err}", flush=True)
            raise SystemExit(err.exit_code) from None
        except OSError as err:
            print(f"error: {unwritable(err)}", flush=True)
            raise SystemExit(EXIT_UNWRITABLE) from None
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
    run.add_argument("--force", action="store_true",
                     help="start over in an --out folder that holds a checkpoint (deletes it)")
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
    check.add_argument("--time-steps", type=int, default=None, metavar="N",
                       help="also build the scene (the shear cell: compact it) and time N of "
                       "its lattice steps on this machine, started as if shearing, and give "
                       "the run's cost at that rate (the plan's cost uses fixed rates)")
    check.add_argument("--threads", type=int, default=1,
                       help="Numba threads for --time-steps")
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
            with interrupt.catching():
                record = run_scene(args.scene_file, args.out, threads=args.threads,
                                   resume=args.resume, force=args.force,
                                   checkpoint_every_s=args.checkpoint_every)
        except REFUSED as err:
            print(f"refused: {err}", file=sys.stderr)
            return EXIT_REFUSED
        except FAILED as err:
            print(f"failed: {err}", file=sys.stderr)
            return EXIT_FAILED
        except interrupt.Interrupted as err:
            print(f"{err}", file=sys.stderr)
            return err.exit_code
        except OSError as err:
            print(f"error: {unwritable(err)}", file=sys.stderr)
            return EXIT_UNWRITABLE
        print(summary_line(record, args.out), file=sys.stderr)
        if args.json:
            print(json.dumps(record, default=float))
        return 0
    if args.command == "check":
        try:
            scene, config = load_scene(args.scene_file)
            if args.time_steps is not None:
                if scene.timed is None:
                    raise ConfigError(f"scene {scene.name!r} has no timing; run check without "
                                      "--time-steps")
                use_threads(args.threads)
            if args.json:
                if scene.plan is None:
                    raise ConfigError(f"scene {scene.name!r} gives its plan as text only; run "
                                      "check without --json")
                plan = scene.plan(config)
                if args.time_steps is not None:
                    plan["timed"] = scene.timed(config, args.time_steps, to_stderr)[0]
                print(json.dumps(plan, default=float))
            else:
                print(scene.check(config))
                if args.time_steps is not None:
                    print(scene.timed(config, args.time_steps, to_stderr)[1])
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
