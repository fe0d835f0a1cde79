"""The time of each part of a step, for the benchmarks that report where a step's time goes.

A step takes ``lap`` and calls ``lap(part)`` after each of its parts; the default,
:func:`no_lap`, does nothing (a Python call, ~0.05 us: nothing next to a step). :class:`Laps`
adds the wall time since the previous call to ``part``.
"""
from __future__ import annotations

import time


def no_lap(part: str) -> None:
    """The ``lap`` of a step that is not being timed."""


class Laps:
    """``laps(part)`` adds the seconds since the previous call (or :meth:`start`) to
    ``seconds[part]``; ``seconds`` keeps the order in which the parts first came."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self._last = time.perf_counter()

    def start(self) -> None:
        """Time from now on (between two timed stretches, what is done is nobody's part)."""
        self._last = time.perf_counter()

    def __call__(self, part: str) -> None:
        now = time.perf_counter()
        self.seconds[part] = self.seconds.get(part, 0.0) + now - self._last
        self._last = now
