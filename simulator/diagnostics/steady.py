"""Steady-state detection and steady-state statistics with autocorrelated samples.

Standard error of the mean by block averaging (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461,
1989): the series is averaged over blocks of 1, 2, 4, ... samples; for blocks longer than the
correlation time the block means are independent and std(block means)/sqrt(n_blocks) is the SEM.
We return the largest estimate over the levels that still have at least ``MIN_BLOCKS`` blocks:
the estimates rise until the blocks decorrelate, then scatter about the plateau, so the maximum is
a slightly conservative plateau value (its own relative error is ~ 1/sqrt(2 (MIN_BLOCKS - 1))).

Known limit: on a short record the plateau is not reached when the correlation time exceeds
the longest block. Measured on AR(1) series (400 realisations each, 2026-12-13): for 150
samples the estimate is 0.80 / 0.56 / 0.42 / 0.30 of the true SEM at lag-1 correlation 0.5 /
0.8 / 0.9 / 0.95 (8 blocks: 0.97 / 0.83 / 0.70 / 0.54); on the viscous shear cells' series
the SEM of Phi and of the wall height roughly doubles from 32 to 8 blocks. Fewer blocks are no
cure: with 8, a transient of 25x the noise over the first tenth of the record inflates the
longest blocks' scatter until the record is called steady from its start
(tests/diagnostics/test_steady.py::test_steady_start_after_transient fails). So the steady test
keeps 32 blocks and may call a slowly fluctuating case unsteady, and the fits floor each case's
SEM with the measured run-to-run scatter (:data:`simulator.analysis.fits.SEM_FLOOR`).

Steady-state criterion: the steady window starts at the earliest candidate time
t_k = k T / N_CANDIDATES (k = 0 .. half of them, so that at least half the record is kept) at
which, for every monitored series, the means of the two halves of [t_k, T] agree within
Z_DRIFT = 2 combined standard errors:  |m1 - m2| < 2 sqrt(sem1^2 + sem2^2).
A transient or a drift makes the halves differ by more than their noise; a series with no such
window is reported as not steady (None).
"""
from __future__ import annotations

import numpy as np

MIN_BLOCKS = 32
N_CANDIDATES = 20
Z_DRIFT = 2.0


def block_sem(x: np.ndarray, min_blocks: int = MIN_BLOCKS) -> float:
    """Standard error of the mean of a correlated series (see module docstring)."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    n = x.size
    if n < 4:
        return float("nan")
    need = min(min_blocks, max(n // 4, 2))
    best = np.std(x, ddof=1) / np.sqrt(n)
    b = x
    while b.size // 2 >= need:
        m = b.size // 2
        b = 0.5 * (b[: 2 * m : 2] + b[1 : 2 * m : 2])
        best = max(best, np.std(b, ddof=1) / np.sqrt(b.size))
    return float(best)


def summarize(x: np.ndarray) -> tuple[float, float, float]:
    """(mean, std of the fluctuations, SEM with autocorrelation) of a steady series."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return float("nan"), float("nan"), float("nan")
    std = float(np.std(x, ddof=1)) if x.size > 1 else float("nan")
    return float(np.mean(x)), std, block_sem(x)


def halves_agree(x: np.ndarray, z: float = Z_DRIFT) -> bool:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size < 8:
        return False
    a, b = x[: x.size // 2], x[x.size // 2:]
    return abs(a.mean() - b.mean()) < z * np.hypot(block_sem(a), block_sem(b))


def steady_start(series: list[np.ndarray], n_candidates: int = N_CANDIDATES) -> int | None:
    """Index where the steady window starts (common to all series), or None if not steady."""
    n = min(len(s) for s in series)
    for k in range(n_candidates // 2 + 1):
        i0 = (k * n) // n_candidates
        if all(halves_agree(np.asarray(s)[i0:n]) for s in series):
            return i0
    return None
