"""Steady-state detection and steady-state statistics with autocorrelated samples.

Standard error of the mean by block averaging (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461,
1989): the series is averaged over blocks of 1, 2, 4, ... samples; for blocks longer than the
correlation time the block means are independent and std(block means)/sqrt(n_blocks) is the SEM.
We return the largest estimate over the levels that still have at least ``MIN_BLOCKS`` blocks:
the estimates rise until the blocks decorrelate, then scatter about the plateau, so the maximum is
a slightly conservative plateau value (its own relative error is ~ 1/sqrt(2 (MIN_BLOCKS - 1))).

Known limit: on a short record the plateau is not reached when the correlation time exceeds
the longest block. Measured on AR(1) series (400 realisations each): for 150
samples the estimate is 0.80 / 0.56 / 0.42 / 0.30 of the true SEM at lag-1 correlation 0.5 /
0.8 / 0.9 / 0.95 (8 blocks: 0.97 / 0.83 / 0.70 / 0.54); on the viscous shear cells' series
the SEM of Phi and of the wall height roughly doubles from 32 to 8 blocks. Fewer blocks are no
cure: with 8, a transient of 25x the noise over the first tenth of the record inflates the
longest blocks' scatter until the record is called steady from its start
(tests/diagnostics/test_steady.py::test_steady_start_after_transient fails). So the steady test
keeps 32 blocks and may call a slowly fluctuating case unsteady, and the fits floor each case's
SEM with the measured run-to-run scatter (:data:`simulator.analysis.fitting.SEM_FLOOR`).

Steady-state criterion: the steady window starts at the earliest candidate time
t_k = k T / N_CANDIDATES (k = 0 .. half of them, so that at least half the record is kept) at
which, for every monitored series, the means of the two halves of [t_k, T] agree within
Z_DRIFT = 2 combined standard errors:  |m1 - m2| < 2 sqrt(sem1^2 + sem2^2).
A transient or a drift makes the halves differ by more than their noise; a series with no such
window is reported as not steady (None).

A run's steady window (:class:`SteadyRule`): the test above on the series a scene names, after
the strain it discards (ramp and transient), the window spanning at least the averaging strain
the scene asks for; a record without one is averaged over the last half of what follows the
discarded strain and flagged not steady. Homogeneity (:func:`homogeneity`): the linear fit of the
time-averaged grain velocity profile over the window has R2 >= HOMOGENEITY_R2 (the instantaneous
profiles of small cells are too noisy to judge by).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simulator.diagnostics.profile import fit_shear_rate

MIN_BLOCKS = 32
N_CANDIDATES = 20
Z_DRIFT = 2.0
#: a case is homogeneous if its time-averaged velocity profile's linear fit has this R2
HOMOGENEITY_R2 = 0.95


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


@dataclass(frozen=True)
class SteadyRule:
    """Where a run's steady window starts (module docstring): after ``skip_strain``, the earliest
    start from which every series of ``series`` passes :func:`steady_start`, provided the window
    spans at least ``min_span_strain`` (samples are ``sample_strain`` apart)."""

    series: tuple[str, ...]
    skip_strain: float
    min_span_strain: float
    sample_strain: float

    def first_after_skip(self, strain) -> int | None:
        """Index of the first sample past ``skip_strain`` (None if the record ends before)."""
        after = np.flatnonzero(np.asarray(strain) >= self.skip_strain)
        return int(after[0]) if after.size else None

    def window_start(self, ts: dict) -> int | None:
        """First sample of the steady window of the record ``ts`` (name -> series, with
        ``strain``), or None if there is none yet."""
        strain = np.asarray(ts["strain"])
        first = self.first_after_skip(strain)
        if first is None:
            return None
        i0 = steady_start([np.asarray(ts[k])[first:] for k in self.series])
        if i0 is None:
            return None
        start = first + i0
        span = strain[-1] - strain[start] + self.sample_strain  # samples are sample_strain apart ...
        return start if span >= self.min_span_strain - 0.5 * self.sample_strain else None  # ... about

    def averaging_start(self, ts: dict) -> tuple[int, bool]:
        """(first sample averaged, steady): the steady window's start, or the last half of the
        record past ``skip_strain`` when there is no window (then not steady)."""
        i0 = self.window_start(ts)
        if i0 is not None:
            return i0, True
        first = self.first_after_skip(ts["strain"])
        first = 0 if first is None else first
        return first + (len(ts["strain"]) - first) // 2, False


def homogeneity(profiles: np.ndarray) -> tuple[float, bool]:
    """(R2, homogeneous) of the linear fit of the time-averaged profile of ``profiles`` (samples,
    slices), the slices evenly spread over the control volume's height."""
    mean_u = np.nanmean(profiles, axis=0)
    n = mean_u.size
    _, _, r2 = fit_shear_rate((np.arange(n) + 0.5) / n, mean_u)
    return r2, bool(r2 >= HOMOGENEITY_R2)


def window_flags(ts: dict, start: int, is_steady: bool) -> dict:
    """The 0-d variables every steady.nc carries beside its statistics (name -> (value, units,
    long_name)): whether a window was found, where the averaging starts, and the homogeneity
    of the time-averaged velocity profile ``ts["profile_u"]`` over it."""
    r2_mean, homogeneous = homogeneity(np.asarray(ts["profile_u"])[start:])
    flag_attrs = {"flag_values": np.array([0, 1], dtype=np.int64)}
    return {"steady": (int(is_steady), "1", "1 if a steady window was detected, else 0",
                       {**flag_attrs, "flag_meanings": "not_steady steady"}),
            "steady_start_strain": (float(ts["strain"][start]), "1",
                                    "strain at which the averaging window starts"),
            "profile_r2_mean": (r2_mean, "1", "R2 of the linear fit of the time-averaged grain "
                                "velocity profile over the steady window"),
            "homogeneous": (int(homogeneous), "1", f"1 if the time-averaged profile has R2 >= "
                            f"{HOMOGENEITY_R2}, else 0",
                            {**flag_attrs, "flag_meanings": "not_homogeneous homogeneous"})}


def drift(strain: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """(slope per unit strain, its standard error) of the least-squares line through ``x``
    against ``strain``. The samples are correlated, so the ordinary error of the slope is
    scaled by the ratio of the residuals' block-averaged sem to their naive one (the
    effective number of independent samples)."""
    strain, x = np.asarray(strain, float), np.asarray(x, float)
    ok = np.isfinite(strain) & np.isfinite(x)
    strain, x = strain[ok], x[ok]
    if strain.size < 8:
        return float("nan"), float("nan")
    slope, intercept = np.polyfit(strain, x, 1)
    res = x - (slope * strain + intercept)
    naive = np.std(res, ddof=1) / np.sqrt(res.size)
    inflation = block_sem(res) / naive if naive > 0 else 1.0
    ols = np.sqrt(np.sum(res**2) / (res.size - 2) / np.sum((strain - strain.mean())**2))
    return float(slope), float(ols * max(inflation, 1.0))


def window_drifts(ts: dict, quantities: dict, start: int) -> dict:
    """``<name>_drift`` and ``<name>_drift_sem`` over the averaging window from ``start``, for
    each name of ``quantities`` (name -> (units, long_name)): how fast a quantity still moves
    per unit strain where it is averaged (a draining case drifts; a steady one does not)."""
    strain = np.asarray(ts["strain"])[start:]
    out = {}
    for name, (units, long_name) in quantities.items():
        slope, sem = drift(strain, np.asarray(ts[name])[start:])
        out[name + "_drift"] = (slope, units, f"slope per unit strain of {long_name} over the "
                                "averaging window (linear fit)")
        out[name + "_drift_sem"] = (sem, units, f"standard error of {name}_drift (samples' "
                                    "correlation included)")
    return out


def window_statistics(ts: dict, names, start: int) -> dict[str, tuple[float, float, float]]:
    """name -> (mean, std, sem) of each series of ``names`` from sample ``start`` on."""
    return {name: summarize(np.asarray(ts[name])[start:]) for name in names}
