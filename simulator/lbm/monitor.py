"""Instability detection: a NaN, a density excursion or a Mach excursion stops the run.

The scan is one parallel pass over the interior; call it every few steps.
It reports the first offending node so the error can name the step, the location and the
quantity instead of leaving garbage in the output.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from simulator.lbm.lattice import CS2

OK, NAN, DENSITY, MACH = 0, 1, 2, 3
_QUANTITY = {NAN: "non-finite distribution (NaN/Inf)", DENSITY: "density deviation |rho/rho0 - 1|",
             MACH: "Mach number |u|/c_s"}


class InstabilityError(RuntimeError):
    """The fluid left the stability window while running."""

    def __init__(self, step: int, y: int, x: int, quantity: str, value: float, bound: float):
        self.step, self.y, self.x, self.quantity, self.value, self.bound = step, y, x, quantity, value, bound
        super().__init__(
            f"fluid instability at step {step}, node (x={x}, y={y}): {quantity} = {value:.4g} "
            f"exceeds the bound {bound:.4g}. Lower the Mach number (smaller time step) or raise "
            f"tau (finer lattice); `python -m simulator check` shows the margins.")


# No fastmath here: the scan must see NaNs, which fastmath's no-NaN flag would let LLVM drop.
_CS = math.sqrt(CS2)


@njit(inline="always", error_model="numpy")
def _bounds(f, y, x):
    """(rho, |rho - 1|, Mach |u| / c_s) of node (y, x), what the monitor bounds."""
    rho = 0.0
    for q in range(9):
        rho += f[q, y, x]
    jx = f[1, y, x] + f[2, y, x] - f[4, y, x] - f[5, y, x] - f[6, y, x] + f[8, y, x]
    jy = f[2, y, x] + f[3, y, x] + f[4, y, x] - f[6, y, x] - f[7, y, x] - f[8, y, x]
    return rho, abs(rho - 1.0), math.sqrt(jx * jx + jy * jy) / rho / _CS


@njit(cache=True, error_model="numpy")
def _first_in_row(f, y, nx, rho_dev_max, mach_max):
    """(kind, x, value) of the first bad node of row y, kind == OK if none: per node a
    non-finite population first, then the density, then the Mach number."""
    for x in range(1, nx + 1):
        for q in range(9):
            v = f[q, y, x]
            if not math.isfinite(v):
                return NAN, x, v
        _, dev, mach = _bounds(f, y, x)
        if dev > rho_dev_max:
            return DENSITY, x, dev
        if mach > mach_max:
            return MACH, x, mach
    return OK, -1, 0.0


@njit(parallel=True, cache=True, error_model="numpy")
def _bad_rows(f, nx, rho_dev_max, mach_max, bad):
    """bad[y] = 1 where row y holds a node that :func:`_first_in_row` reports, else 0: a
    non-finite population makes rho non-finite, so one test on rho stands for the nine on the
    populations, and the loop has no exit (rows in parallel, each row's loop vectorised)."""
    ny = f.shape[1] - 2
    for y in prange(1, ny + 1):
        hit = False
        for x in range(1, nx + 1):
            rho, dev, mach = _bounds(f, y, x)
            hit |= (not math.isfinite(rho)) | (dev > rho_dev_max) | (mach > mach_max)
        bad[y] = 1 if hit else 0


def scan(f, nx, rho_dev_max, mach_max):
    """Return (kind, y, x, value) of the first bad interior node in row-major order (as
    :func:`_first_in_row` judges a node; y, x from 0), kind == OK if none: the rows are
    flagged in one parallel pass, then the first flagged row is searched node by node."""
    bad = np.zeros(f.shape[1], dtype=np.uint8)
    _bad_rows(f, nx, rho_dev_max, mach_max, bad)
    for y in np.flatnonzero(bad):
        kind, x, value = _first_in_row(f, y, nx, rho_dev_max, mach_max)
        if kind != OK:
            return kind, int(y) - 1, x - 1, value
    return OK, -1, -1, 0.0


def check(f, nx: int, step: int, rho_dev_max: float, mach_max: float) -> None:
    """Raise :class:`InstabilityError` if any interior node of ``f`` is out of bounds."""
    kind, y, x, value = scan(f, nx, rho_dev_max, mach_max)
    if kind != OK:
        bound = {NAN: float("nan"), DENSITY: rho_dev_max, MACH: mach_max}[kind]
        raise InstabilityError(step, y, x, _QUANTITY[kind], value, bound)


@njit(cache=True, error_model="numpy")
def fluid_extremes(f, nx, owner):
    """(mass, nodes, max |rho - 1|, max Mach) over the interior fluid nodes (``owner < 0``).

    mass = sum_nodes rho, in lattice units (a node at rho_f holds 1). For the run records of
    :mod:`simulator.scenes.shear_cell` (sampled, one pass, no allocation); ``owner`` is the
    haloed solid map of :class:`simulator.coupling.mapping.Mapping`."""
    ny = f.shape[1] - 2
    mass = 0.0
    nodes = 0
    dev_max = 0.0
    mach_max = 0.0
    for y in range(1, ny + 1):
        for x in range(1, nx + 1):
            if owner[y, x] >= 0:
                continue
            rho, dev, mach = _bounds(f, y, x)
            mass += rho
            nodes += 1
            # not max(): a NaN must win, so that a record never hides one
            if not dev <= dev_max:
                dev_max = dev
            if not mach <= mach_max:
                mach_max = mach
    return mass, nodes, dev_max, mach_max
