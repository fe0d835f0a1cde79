"""Numba's thread count for one job, checked in one place for every entry point.

Neither Snakemake nor SLURM limits Numba: left at its default (all cores), two jobs on 2 cores
ran 4 threads and each ~20x slower (measured in the stability study). So every job entry point
(``python -m simulator run``, the benchmarks, the workflow's study jobs) calls :func:`use_threads`
with the thread count it was given.
"""
from __future__ import annotations

import numba

from simulator.config import ConfigError

#: how a workflow job names its thread count in a refusal (Snakemake's ``threads`` of the rule,
#: from the config key ``threads``)
RULE_THREADS = "threads (the rule's threads)"


def use_threads(threads, name: str = "--threads") -> int:
    """Set Numba's thread count to ``threads``, or refuse it naming ``name`` and the bound.

    Refused: a non-integer or a count outside [1, NUMBA_NUM_THREADS] (Numba cannot start more
    threads than it was configured with at import)."""
    most = numba.config.NUMBA_NUM_THREADS
    if isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= most:
        raise ConfigError(f"{name}={threads!r} must be an integer in [1, {most}] "
                          "(ask for fewer threads, or set NUMBA_NUM_THREADS to allow more)")
    numba.set_num_threads(threads)
    return threads
