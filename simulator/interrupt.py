"""Interruption: SIGINT (Ctrl-C) and SIGTERM (a batch system's time limit) end a run cleanly.

Inside :func:`catching` (the command line's ``run`` and the workflow's jobs), a signal that
arrives while a run is :func:`held` at work on its steps is kept until the next step boundary:
the runner asks :func:`pending`, writes its checkpoint and raises :class:`Interrupted`, so the
run can resume from where it was stopped. Outside a held region (building the scene, compiling
the kernels) there is nothing to keep, and the signal raises :class:`Interrupted` at once.
Further signals while one is pending are ignored: a batch system may send SIGTERM twice (srun
forwards it and slurmstepd signals every process of the step), and a workflow engine passes a
Ctrl-C on; the run stops within one step anyway (SIGKILL still ends it at once, losing at most
what came after its last checkpoint).

:class:`Interrupted` is a ``BaseException`` like ``KeyboardInterrupt``: ``except Exception``
handlers on the way do not swallow it. Its exit code is 128 + the signal number, as a shell
reports a process ended by that signal (130 for SIGINT, 143 for SIGTERM).
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

SIGNALS = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}


class Interrupted(BaseException):
    """A run ended by SIGINT or SIGTERM; the message says where and how to go on."""

    def __init__(self, signum: int, message: str):
        super().__init__(message)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    @property
    def name(self) -> str:
        return SIGNALS.get(self.signum, f"signal {self.signum}")


class _Gate:
    holding = 0
    pending: int | None = None


def _handler(signum, frame):
    if _Gate.holding:
        if _Gate.pending is None:
            _Gate.pending = signum
        return
    raise Interrupted(signum, f"interrupted by {SIGNALS[signum]} before the run kept a "
                              "checkpoint of this stage; run it again")


@contextmanager
def catching():
    """Turn SIGINT and SIGTERM into :class:`Interrupted` for the duration (main thread only,
    where Python delivers signals; elsewhere the handlers stay as they are)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        _Gate.pending = None


@contextmanager
def held():
    """Keep a signal that arrives inside until :func:`pending` is asked (nestable)."""
    _Gate.holding += 1
    try:
        yield
    finally:
        _Gate.holding -= 1


def pending() -> int | None:
    """The signal kept since the last call, if any (and forget it)."""
    signum, _Gate.pending = _Gate.pending, None
    return signum
