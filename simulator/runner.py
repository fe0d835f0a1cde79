"""Long runs that behave: progress on stderr, periodic checkpoints, resume, wall-time record.

A scene hands :func:`run_steps` its state (any picklable object: frozen dataclasses of arrays),
a function ``advance(state, n) -> state`` and the number of steps. The loop advances in chunks,
prints a progress line (steps, strain or time, throughput, ETA) at most every
``progress_every_s`` seconds, and writes a checkpoint every ``checkpoint_every_s`` seconds
(atomically: a killed job leaves the previous checkpoint intact). ``resume=True`` continues
from the checkpoint; since ``advance`` is deterministic and chunking does not change the
sequence of steps, a resumed run ends bitwise equal to an uninterrupted one (tested).

A checkpoint records the ``fingerprint`` of the run (the case hash and the package version);
resuming with another fingerprint is refused rather than silently mixing two configurations.
"""
from __future__ import annotations

import math
import pickle
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from simulator.io import atomic_path

CHECKPOINT_FORMAT = 1


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be resumed (missing, corrupt or from another configuration)."""


@dataclass(frozen=True)
class Checkpoint:
    steps_done: int
    state: Any
    fingerprint: str
    format: int = CHECKPOINT_FORMAT


def save_checkpoint(path: str | Path, ckpt: Checkpoint) -> None:
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        pickle.dump(ckpt, fh, protocol=pickle.HIGHEST_PROTOCOL)


def load_checkpoint(path: str | Path, fingerprint: str) -> Checkpoint:
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"--resume: no checkpoint at {path}; run without --resume to start")
    try:
        with open(path, "rb") as fh:
            ckpt = pickle.load(fh)
    except Exception as err:  # a truncated or foreign file
        raise CheckpointError(f"checkpoint {path} cannot be read ({err}); delete it to restart") from err
    if not isinstance(ckpt, Checkpoint) or ckpt.format != CHECKPOINT_FORMAT:
        raise CheckpointError(f"checkpoint {path} has an unknown format; delete it to restart")
    if ckpt.fingerprint != fingerprint:
        raise CheckpointError(
            f"checkpoint {path} belongs to another run (fingerprint {ckpt.fingerprint!r}, this run "
            f"{fingerprint!r}: case or code changed); delete it to restart")
    return ckpt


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
        most = "at most " if self.upper_bound else ""
        line = (f"{self.label}: {self.unit} {steps_done * self.unit_per_step:.4g} of {most}"
                f"{self.total_steps * self.unit_per_step:.4g} ({pct:.1f} %), {self.count} "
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
              on_error: Callable[[Any, Exception], None] | None = None):
    """Advance ``state`` by ``n_steps`` in chunks of ``chunk`` steps; returns the final state.

    ``until(state)``, asked after every chunk, ends the run early when it returns True (a run
    whose length is decided by what it measures, e.g. a steady state reached before the most
    it may take), and once more on a resumed state; it must depend on the state alone, so that
    a resumed run stops where an uninterrupted one does.

    ``on_chunk(state, steps_done)`` is called after every chunk (sampling, monitors): it must not
    modify the state, so that chunking and resuming leave the result unchanged. With ``resume``,
    the state and the step count come from the checkpoint, and ``on_chunk`` sees only the
    chunks that remain (samples taken before the kill must be part of the state to survive).
    """
    if n_steps < 0 or chunk < 1:
        raise ValueError(f"n_steps={n_steps} must be >= 0 and chunk={chunk} >= 1")
    done = 0
    if resume:
        if checkpoint_path is None:
            raise CheckpointError("--resume needs a checkpoint path")
        ckpt = load_checkpoint(checkpoint_path, fingerprint)
        state, done = ckpt.state, ckpt.steps_done
    # A checkpoint is written before ``until`` is asked, so a run killed between the two must
    # ask it again on the resumed state, or it would run past the step where it stopped.
    stop = resume and until is not None and until(state)
    last_save = time.perf_counter()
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
        if checkpoint_path is not None and time.perf_counter() - last_save >= checkpoint_every_s:
            save_checkpoint(checkpoint_path, Checkpoint(done, state, fingerprint))
            last_save = time.perf_counter()
        stop = until is not None and until(state)
    if progress is not None:
        progress(done, force=True)
    return state
