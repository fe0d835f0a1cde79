"""Output folders, prepared before a run takes its first step.

- :func:`probe` makes the folder and writes a file there, so that a folder that cannot be
  written (EACCES, EROFS) is found in a second, not after the run;
- :func:`claim` refuses a folder that holds a checkpoint unless the run resumes it or is told
  to start over (``force``): rerunning without ``--resume`` must not overwrite a further-along
  run;
- :func:`clear` removes the outputs a previous run left there (a fresh start), so that a
  folder never shows results beside the outputs of another run (a stale ``failure.json``
  beside new results, old results beside a new failure), and what a run wrote of its results
  before an error stopped it (no partial set of results that looks complete);
- :func:`finished` finds the complete results of the very run about to start, so that a
  workflow job retried after its results were written (killed at a time limit just after)
  keeps them instead of running the case again.
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from simulator.runner import CheckpointError, peek_checkpoint

CHECKPOINT = "checkpoint.pkl"
FAILURE = "failure.json"
#: the run record, written last of a run's results (atomically), with the run's fingerprint
RECORD = "run.json"


def probe(out_dir: str | Path) -> Path:
    """Make ``out_dir`` (and its parents) and check that a file can be written in it; OSError
    (naming the path) otherwise."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=".write-probe-", dir=out)
    os.close(fd)
    os.unlink(name)
    return out


def claim(out_dir: Path, fingerprint: str, *, resume: bool, force: bool) -> str | None:
    """Check the folder's checkpoint against the run about to start; returns a line to report
    (None when there is nothing to say). Without ``resume`` a checkpoint is refused
    (CheckpointError naming both ways on), or deleted with ``force``."""
    path = out_dir / CHECKPOINT
    if resume:
        return None  # the runner loads it and checks the fingerprint
    try:
        header = peek_checkpoint(path)
    except CheckpointError:
        if not force:
            raise
        header = {"fingerprint": None, "where": "an unreadable checkpoint"}
    if header is None:
        return None
    same = header["fingerprint"] == fingerprint
    whose = "this run's checkpoint" if same else "the checkpoint of another run (another case or version)"
    if not force:
        way_on = ("--resume to continue it or --force to start over (deleting it)" if same
                  else "--force to start over (deleting it) or another --out")
        raise CheckpointError(f"{out_dir} holds {whose}, at {header['where']}: pass {way_on}")
    path.unlink()
    return f"--force: deleted {whose} in {out_dir} (it was at {header['where']})"


def clear(out_dir: Path, names: tuple[str, ...]) -> list[str]:
    """Remove the files and folders of ``names`` that a previous run left in ``out_dir``;
    returns the names removed."""
    removed = []
    for name in names:
        path = out_dir / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        elif path.exists() or path.is_symlink():
            path.unlink()
        else:
            continue
        removed.append(name)
    return removed


def sweep(out_dir: Path, names: tuple[str, ...]) -> list[str]:
    """Remove the temporaries (``.<name>.*.tmp``, :func:`simulator.io.atomic_path`) that a killed
    writer left beside the files of ``names``; returns those removed. Safe because one run
    writes a folder at a time."""
    removed = []
    for name in names:
        for tmp in out_dir.glob(f".{name}.*.tmp"):
            tmp.unlink(missing_ok=True)
            removed.append(tmp.name)
    return removed


def finished(out_dir: str | Path, fingerprint: str, results: tuple[str, ...]) -> dict | None:
    """The run record of ``out_dir`` when it holds the complete results of the run of
    ``fingerprint`` (its record, written last, names that fingerprint; every file of ``results``
    is there; no checkpoint says the run is still under way); None otherwise."""
    out = Path(out_dir)
    if (out / CHECKPOINT).exists() or not all((out / name).exists() for name in results):
        return None
    try:
        with open(out / RECORD) as fh:
            record = json.load(fh)
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) and record.get("fingerprint") == fingerprint else None
