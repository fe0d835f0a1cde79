"""What every benchmark shares: enough repetitions for a median, a valid thread count, and a
fluid state advanced by the step being timed."""
from __future__ import annotations

from dataclasses import dataclass

from simulator.config import ConfigError
from simulator.lbm.solver import Fluid, FluidState, step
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


@dataclass
class FluidSteps:
    """``steps(n)`` advances ``state`` by n pure fluid steps (the reference a coupled or kernel
    rate is quoted against); ``state`` is the latest."""

    fluid: Fluid
    state: FluidState

    def __call__(self, n: int) -> None:
        s = self.state
        for _ in range(n):
            s = step(self.fluid, s)
        self.state = s
