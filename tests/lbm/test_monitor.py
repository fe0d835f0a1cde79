"""The run-time monitor (simulator.lbm.monitor): the first bad node in row-major order, judged
node by node as a NaN, then the density, then the Mach number, against a NumPy reference."""
import math

import numba
import numpy as np
import pytest

from simulator.lbm import monitor
from simulator.lbm.lattice import CS2, EX, EY
from simulator.lbm.solver import FluidState

RHO_DEV, MACH = 0.1, 0.3


def reference(f, nx):
    """(kind, y, x, value) of the first bad interior node by plain NumPy, y and x from 0."""
    fi = f[:, 1:-1, 1:nx + 1]
    with np.errstate(all="ignore"):
        rho = fi.sum(axis=0)
        jx = np.tensordot(EX, fi, 1)
        jy = np.tensordot(EY, fi, 1)
        dev = np.abs(rho - 1.0)
        mach = np.hypot(jx, jy) / rho / math.sqrt(CS2)
    for y in range(fi.shape[1]):
        for x in range(fi.shape[2]):
            bad = ~np.isfinite(fi[:, y, x])
            if bad.any():
                return monitor.NAN, y, x, fi[np.argmax(bad), y, x]
            if dev[y, x] > RHO_DEV:
                return monitor.DENSITY, y, x, dev[y, x]
            if mach[y, x] > MACH:
                return monitor.MACH, y, x, mach[y, x]
    return monitor.OK, -1, -1, 0.0


def state(seed=0, ny=37, nx=23):
    """A fluid near rest with a small random velocity: no node out of bounds."""
    rng = np.random.default_rng(seed)
    u = 0.02 * rng.standard_normal((2, ny, nx))
    s = FluidState.at_equilibrium(1 + 0.01 * rng.standard_normal((ny, nx)), u[0], u[1])
    s.f[:, 0, :] = np.nan  # halo rows and columns are not the monitor's: never reported
    s.f[:, :, 0] = np.inf
    return s


# (expected kind, [(plane, y, x, added to f there)]) with haloed indices: NaN and inf added give
# NaN and inf; +-0.1 on two opposite planes keeps rho and adds 0.2 to j_x, Mach 0.35.
N, D, M, OK = monitor.NAN, monitor.DENSITY, monitor.MACH, monitor.OK
PLANTED = {
    "none": (OK, []),
    "nan": (N, [(3, 5, 7, np.nan)]),
    "inf": (N, [(0, 30, 2, np.inf)]),
    "density": (D, [(0, 9, 4, 0.5)]),
    "mach": (M, [(1, 12, 6, 0.1), (5, 12, 6, -0.1)]),
    "first row wins": (D, [(0, 20, 3, np.nan), (0, 8, 19, 0.3)]),
    "first node of a row wins": (D, [(0, 8, 19, np.nan), (0, 8, 2, 0.3)]),
    "nan before density at one node": (N, [(0, 14, 9, 2.0), (6, 14, 9, np.nan)]),
    "density before mach at one node": (D, [(1, 3, 3, 0.9)]),
}


@pytest.mark.parametrize("case", PLANTED)
@pytest.mark.parametrize("threads", [1, 2])
def test_the_monitor_reports_the_first_bad_node_as_the_reference_does(case, threads):
    kind, planted = PLANTED[case]
    s = state()
    for q, y, x, v in planted:
        s.f[q, y, x] += v
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        got = monitor.scan(s.f, s.nx, RHO_DEV, MACH)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    want = reference(s.f, s.nx)
    assert got[0] == want[0] == kind
    assert got[1:3] == want[1:3]
    assert got[3] == want[3] or (math.isnan(got[3]) and math.isnan(want[3]))
    if planted:
        assert got[1:3] == (planted[-1][1] - 1, planted[-1][2] - 1)


def test_check_names_the_node_the_quantity_and_the_bound():
    s = state()
    s.f[0, 9, 4] += 0.5
    with pytest.raises(monitor.InstabilityError, match=r"step 17, node \(x=3, y=8\): density"):
        monitor.check(s.f, s.nx, 17, RHO_DEV, MACH)
