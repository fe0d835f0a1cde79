"""Long runs that behave: progress, checkpoints, resume, interruption, and a record of segments.

A scene hands :func:`run_steps` its state (any picklable object: frozen dataclasses of arrays),
a function ``advance(state, n) -> state`` and the number of steps. The loop advances in chunks,
prints a progress line (steps, strain or time, throughput, ETA) at most every
``progress_every_s`` seconds, and writes a checkpoint every ``checkpoint_every_s`` seconds and
once more at its end (atomically: a killed job leaves the previous checkpoint intact).
``resume=True`` continues from the checkpoint; since ``advance`` is deterministic and chunking
does not change the sequence of steps, a resumed run ends bitwise equal to an uninterrupted one
(tested). SIGINT or SIGTERM (:mod:`simulator.interrupt`) ends the loop at the next chunk
boundary with a checkpoint and :class:`~simulator.interrupt.Interrupted`.

A checkpoint records the ``fingerprint`` of the run (the case hash and the package version);
resuming with another fingerprint is refused rather than silently mixing two configurations. It
also records the :class:`Segment` s run so far (steps and wall time of each process that worked
on the run), so that the wall time of a resumed run adds up over all of them. The file holds two
pickles, a small header then the state, so that :func:`peek_checkpoint` reads the header alone.
"""
from __future__ import annotations

import dataclasses
import errno
import math
import pickle
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from simulator import interrupt
from simulator.io import atomic_path

#: the layout of a checkpoint and of the states it pickles: raised whenever a pickled state's
#: fields change, so that a checkpoint of another layout is refused with a message instead of
#: failing inside a step
CHECKPOINT_FORMAT = 3


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be resumed (missing, corrupt or from another configuration)."""


@dataclass(frozen=True)
class Segment:
    """One process's part of a run: the steps it kept (those of its last checkpoint, for a
    process killed without one at its end), its wall time [s] from its start to then, the part
    of it spent stepping, and how it ended ("done", "checkpoint" for one killed after its last
    checkpoint, "SIGINT", "SIGTERM")."""

    steps_from: int
    steps_to: int
    wall_s: float
    stepping_s: float
    ended: str


@dataclass(frozen=True)
class Checkpoint:
    steps_done: int
    state: Any
    fingerprint: str
    segments: tuple = ()
    where: str = ""
    format: int = CHECKPOINT_FORMAT

    @property
    def header(self) -> dict:
        return {"format": self.format, "fingerprint": self.fingerprint,
                "steps_done": self.steps_done, "where": self.where, "segments": self.segments}


def save_checkpoint(path: str | Path, ckpt: Checkpoint) -> None:
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        pickle.dump(ckpt.header, fh, protocol=pickle.HIGHEST_PROTOCOL)
        pickle.dump(ckpt.state, fh, protocol=pickle.HIGHEST_PROTOCOL)


def peek_checkpoint(path: str | Path) -> dict | None:
    """The header of the checkpoint at ``path`` (format, fingerprint, steps_done, where,
    segments) without reading its state; None if there is none; CheckpointError if unreadable."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        with open(path, "rb") as fh:
            header = pickle.load(fh)
    except Exception as err:  # a truncated or foreign file
        raise CheckpointError(f"checkpoint {path} cannot be read ({err}); delete it to restart") from err
    if not isinstance(header, dict) or header.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"checkpoint {path} has an unknown format (written by another "
                              "version); delete it to restart")
    return header


def load_checkpoint(path: str | Path, fingerprint: str) -> Checkpoint:
    path = Path(path)
    header = peek_checkpoint(path)
    if header is None:
        raise CheckpointError(f"--resume: no checkpoint at {path}; run without --resume to start")
    if header["fingerprint"] != fingerprint:
        raise CheckpointError(
            f"checkpoint {path} belongs to another run (fingerprint {header['fingerprint']!r}, "
            f"this run {fingerprint!r}: case or code changed); delete it to restart")
    try:
        with open(path, "rb") as fh:
            pickle.load(fh)
            state = pickle.load(fh)
    except Exception as err:
        raise CheckpointError(f"checkpoint {path} cannot be read ({err}); delete it to restart") from err
    return Checkpoint(header["steps_done"], state, fingerprint, tuple(header["segments"]),
                      header["where"])


def state_bytes(obj) -> int:
    """The bytes of the arrays in ``obj`` (dataclasses, tuples, lists, dicts of arrays and
    numbers): about the size of its checkpoint."""
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return sum(state_bytes(getattr(obj, f.name)) for f in dataclasses.fields(obj))
    if isinstance(obj, (tuple, list)):
        return sum(state_bytes(v) for v in obj)
    if isinstance(obj, dict):
        return sum(state_bytes(v) for v in obj.values())
    return 8


def require_space(folder: str | Path, needed_bytes: int, what: str) -> None:
    """Refuse (OSError ENOSPC, naming the folder and the sizes) when ``folder``'s file system
    has less free space than ``needed_bytes``."""
    free = shutil.disk_usage(folder).free
    if free < needed_bytes:
        raise OSError(errno.ENOSPC, f"{free / 1e6:.1f} MB free, {what} needs about "
                      f"{needed_bytes / 1e6:.1f} MB: free space or choose another --out", str(folder))


def format_eta(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h:d}:{m:02d}:{s:02d}"


@dataclass
class Progress:
    """Progress line on stderr: ``label: <unit> u of <total> (x %), <count> a/b, <rate>, ETA``.

    ``unit_per_step`` converts steps to the physical measure of progress (strain per step for a
    shear cell, seconds per step otherwise); ``count`` names what a step of the loop is (a
    sample of a shear cell); ``nodes`` turns the rate into MLUPS (lattice nodes updated per
    counted step). ``upper_bound``: the total is the most the run may take (a shear cell stops
    earlier once steady), so the line says "at most" and the ETA is marked as a bound. ``emit``
    receives each line (default: standard error).
    """

    label: str
    total_steps: int
    unit: str = "steps"
    unit_per_step: float = 1.0
    nodes: int = 0
    every_s: float = 10.0
    emit: Callable[[str], None] | None = None
    count: str = "step"
    upper_bound: bool = False

    def __post_init__(self):
        self._t0 = time.perf_counter()
        self._last = -math.inf
        self._start_steps = None
        self._printed = None

    def where(self, steps_done: int) -> str:
        """How far ``steps_done`` is, in the run's unit: ``strain 1.2 of at most 30``."""
        most = "at most " if self.upper_bound else ""
        return (f"{self.unit} {steps_done * self.unit_per_step:.4g} of {most}"
                f"{self.total_steps * self.unit_per_step:.4g}")

    def __call__(self, steps_done: int, force: bool = False) -> None:
        now = time.perf_counter()
        if self._start_steps is None:
            self._start_steps = steps_done
        if not force and now - self._last < self.every_s:
            return
        if force and steps_done == self._printed:
            return  # the final line was just printed
        self._last = now
        self._printed = steps_done
        elapsed = now - self._t0
        ran = steps_done - self._start_steps
        rate = ran / elapsed if elapsed > 0 and ran > 0 else float("nan")
        eta = (self.total_steps - steps_done) / rate if rate > 0 else float("inf")
        if not rate > 0:
            speed = "rate ?"
        elif self.nodes:
            speed = f"{rate * self.nodes / 1e6:.1f} MLUPS"
        else:
            speed = f"{rate:.0f} steps/s"
        pct = 100.0 * steps_done / max(self.total_steps, 1)
        line = (f"{self.label}: {self.where(steps_done)} ({pct:.1f} %), {self.count} "
                f"{steps_done}/{self.total_steps}, {speed}, ETA {'<= ' if self.upper_bound else ''}"
                f"{format_eta(eta)}")
        if self.emit is None:
            print(line, file=sys.stderr, flush=True)
        else:
            self.emit(line)


def run_steps(state, advance: Callable[[Any, int], Any], n_steps: int, *, chunk: int,
              checkpoint_path: str | Path | None = None, checkpoint_every_s: float = 300.0,
              fingerprint: str = "", resume: bool = False, progress: Progress | None = None,
              on_chunk: Callable[[Any, int], None] | None = None,
              until: Callable[[Any], bool] | None = None,
              on_error: Callable[[Any, Exception], None] | None = None,
              segments: list | None = None, started_s: float | None = None):
    """Advance ``state`` by ``n_steps`` in chunks of ``chunk`` steps; returns the final state.

    ``until(state)``, asked after every chunk, ends the run early when it returns True (a run
    whose length is decided by what it measures, e.g. a steady state reached before the most
    it may take), and once more on a resumed state; it must depend on the state alone, so that
    a resumed run stops where an uninterrupted one does.

    ``on_chunk(state, steps_done)`` is called after every chunk (sampling, monitors): it must not
    modify the state, so that chunking and resuming leave the result unchanged. With ``resume``,
    the state and the step count come from the checkpoint, and ``on_chunk`` sees only the
    chunks that remain (samples taken before the kill must be part of the state to survive).

    ``segments``, a list, receives the :class:`Segment` s of the earlier processes of a resumed
    run (from its checkpoint); ``started_s`` is the ``time.perf_counter()`` at which this
    process started on the run (default: now), from which checkpoints count its wall time.
    A SIGINT or SIGTERM kept by :mod:`simulator.interrupt` is answered at the next chunk
    boundary: a checkpoint (where there is a path), then
    :class:`~simulator.interrupt.Interrupted` saying where the run stopped.
    """
    if n_steps < 0 or chunk < 1:
        raise ValueError(f"n_steps={n_steps} must be >= 0 and chunk={chunk} >= 1")
    t_loop = time.perf_counter()
    started_s = t_loop if started_s is None else started_s
    done, earlier = 0, ()
    if resume:
        if checkpoint_path is None:
            raise CheckpointError("--resume needs a checkpoint path")
        ckpt = load_checkpoint(checkpoint_path, fingerprint)
        state, done, earlier = ckpt.state, ckpt.steps_done, ckpt.segments
    if segments is not None:
        segments.extend(earlier)
    first = done

    def where(steps: int) -> str:
        return progress.where(steps) if progress is not None else f"step {steps} of {n_steps}"

    def save(steps: int, ended: str) -> None:
        now = time.perf_counter()
        mine = Segment(first, steps, now - started_s, now - t_loop, ended)
        save_checkpoint(checkpoint_path, Checkpoint(steps, state, fingerprint,
                                                    (*earlier, mine), where(steps)))

    # A checkpoint is written before ``until`` is asked, so a run killed between the two must
    # ask it again on the resumed state, or it would run past the step where it stopped.
    stop = resume and until is not None and until(state)
    last_save, saved_at = time.perf_counter(), done
    with interrupt.held():
        while done < n_steps and not stop:
            k = min(chunk, n_steps - done)
            try:
                state = advance(state, k)
            except Exception as err:
                if on_error is not None:
                    on_error(state, err)
                raise
            done += k
            if on_chunk is not None:
                on_chunk(state, done)
            if progress is not None:
                progress(done)
            signum = interrupt.pending()
            if checkpoint_path is not None and (
                    signum is not None or time.perf_counter() - last_save >= checkpoint_every_s):
                save(done, "checkpoint" if signum is None else interrupt.SIGNALS[signum])
                last_save, saved_at = time.perf_counter(), done
            if signum is not None:
                raise interrupt.Interrupted(signum, _interrupted(signum, where(done), checkpoint_path))
            stop = until is not None and until(state)
        # The end too, so that outputs that fail to be written (a full disk) lose no steps.
        if checkpoint_path is not None and saved_at != done:
            save(done, "checkpoint")
    if progress is not None:
        progress(done, force=True)
    return state


def _interrupted(signum: int, where: str, checkpoint_path) -> str:
    name = interrupt.SIGNALS[signum]
    if checkpoint_path is None:
        return f"interrupted by {name} at {where}; this run writes no checkpoint: run it again"
    return (f"interrupted by {name} at {where}; checkpoint {checkpoint_path}: rerun the same "
            "command with --resume to continue")
