"""Checks every benchmark shares: enough repetitions for a median, a valid thread count."""
from __future__ import annotations

from simulator.scenes.config import ConfigError
from simulator.threads import use_threads


def set_threads(threads: int) -> None:
    """Set Numba's threads, or exit with the message that names ``--threads`` and its bound."""
    try:
        use_threads(threads)
    except ConfigError as err:
        raise SystemExit(str(err)) from None


def prepare(reps: int, threads: int) -> None:
    """Refuse fewer than 5 repetitions or a thread count Numba cannot give; set the threads."""
    if reps < 5:
        raise SystemExit(f"--reps={reps}: a median needs at least 5 repetitions")
    set_threads(threads)
