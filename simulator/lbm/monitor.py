"""Instability detection: a NaN, a density excursion or a Mach excursion stops the run.

The scan is one pass over the interior; call it every few steps (cost ~ one tenth of a step).
It reports the first offending node so the error can name the step, the location and the
quantity instead of leaving garbage in the output.
"""
from __future__ import annotations

import math

from numba import njit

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
@njit(cache=True, error_model="numpy")
def scan(f, nx, rho_dev_max, mach_max):
    """Return (kind, y, x, value) of the first bad interior node, kind == OK if none."""
    ny = f.shape[1] - 2
    cs = math.sqrt(CS2)
    for y in range(1, ny + 1):
        for x in range(1, nx + 1):
            rho = 0.0
            jx = 0.0
            jy = 0.0
            for q in range(9):
                v = f[q, y, x]
                if not math.isfinite(v):
                    return NAN, y - 1, x - 1, v
                rho += v
            jx = f[1, y, x] + f[2, y, x] - f[4, y, x] - f[5, y, x] - f[6, y, x] + f[8, y, x]
            jy = f[2, y, x] + f[3, y, x] + f[4, y, x] - f[6, y, x] - f[7, y, x] - f[8, y, x]
            dev = abs(rho - 1.0)
            if dev > rho_dev_max:
                return DENSITY, y - 1, x - 1, dev
            mach = math.sqrt(jx * jx + jy * jy) / rho / cs
            if mach > mach_max:
                return MACH, y - 1, x - 1, mach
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
    cs = math.sqrt(CS2)
    mass = 0.0
    nodes = 0
    dev_max = 0.0
    mach_max = 0.0
    for y in range(1, ny + 1):
        for x in range(1, nx + 1):
            if owner[y, x] >= 0:
                continue
            rho = 0.0
            for q in range(9):
                rho += f[q, y, x]
            jx = f[1, y, x] + f[2, y, x] - f[4, y, x] - f[5, y, x] - f[6, y, x] + f[8, y, x]
            jy = f[2, y, x] + f[3, y, x] + f[4, y, x] - f[6, y, x] - f[7, y, x] - f[8, y, x]
            mass += rho
            nodes += 1
            # not max(): a NaN must win, so that a record never hides one
            dev = abs(rho - 1.0)
            if not dev <= dev_max:
                dev_max = dev
            mach = math.sqrt(jx * jx + jy * jy) / rho / cs
            if not mach <= mach_max:
                mach_max = mach
    return mass, nodes, dev_max, mach_max
