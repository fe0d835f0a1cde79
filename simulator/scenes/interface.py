"""What every scene offers, declared once: load, check, run, and whether it can resume.

A scene module exposes one :class:`Scene` named ``SCENE``; the command line
(``python -m simulator run | check``) and the workflow use only this interface:

- ``load(mapping) -> config``: the validated settings of a scene file (the mapping without its
  ``scene`` key); :class:`simulator.config.ConfigError` names the offending key;
- ``check(config) -> str``: what a run would do (lattice, stability margins, estimated cost),
  without running; raises the refusal (:class:`simulator.units.StabilityError`) instead;
- ``run(config, out_dir, progress=to_stderr) -> dict``: run and write the outputs to
  ``out_dir``; returns the run record (what ``run.json`` holds). ``progress`` receives one line
  of text at a time;
- ``resumable``: whether ``run`` writes checkpoints; such a ``run`` also takes ``resume`` (continue
  a killed run from its checkpoint) and ``checkpoint_every_s``;
- ``plan``: ``plan(config) -> dict``, what ``check`` prints as numbers (``check --json``), or
  None for a scene that gives its plan as text only.

Callers go through :meth:`Scene.start`, which refuses ``--resume`` where a scene cannot.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any, Callable

from simulator.config import ConfigError


def to_stderr(line: str) -> None:
    """The default progress: one line on standard error, flushed (logs show it at once)."""
    print(line, file=sys.stderr, flush=True)


def silent(line: str) -> None:
    """A progress that prints nothing (tests, studies that log elsewhere)."""


@dataclass(frozen=True)
class Scene:
    name: str
    load: Callable[[dict], Any]
    check: Callable[[Any], str]
    run: Callable[..., dict]
    resumable: bool
    plan: Callable[[Any], dict] | None = None

    def start(self, config, out_dir, *, resume: bool = False, progress=to_stderr,
              checkpoint_every_s: float | None = None) -> dict:
        """``run`` with what this scene supports: ``resume`` and a checkpoint interval only
        where ``resumable`` (refused otherwise, naming the scene)."""
        if not self.resumable:
            if resume:
                raise ConfigError(f"scene {self.name!r} cannot resume (it writes no checkpoint); "
                                  "run it again without --resume")
            return self.run(config, out_dir, progress=progress)
        options = {} if checkpoint_every_s is None else {"checkpoint_every_s": checkpoint_every_s}
        return self.run(config, out_dir, resume=resume, progress=progress, **options)
