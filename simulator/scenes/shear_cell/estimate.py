"""What a shear-cell run would do, without compacting or running: ``python -m simulator check``."""
from __future__ import annotations

import math

from simulator.dem import contacts as ct
from simulator.dem.integrate import DEFAULT_DT_FRACTION
from simulator.scenes import cost
from simulator.scenes.shear_cell.plan import plan_lattice, planned_column_height, start_phi
from simulator.scenes.shear_cell.settings import Case


def check(case: Case) -> str:
    """Lattice, margins, DEM sub-steps and an estimated cost; raises the refusal
    (StabilityError) when the case is outside the window.

    The column height is :func:`planned_column_height` (``run`` uses the compacted or
    stretched height, a few percent different); the cost uses the coupled rate of
    :mod:`simulator.scenes.cost` (DEM included)."""
    ph, m, run = case.physical, case.material, case.run
    phi0, column = start_phi(case), planned_column_height(case)
    lat, ny, nx, height = plan_lattice(case, column)
    dt = lat.units.dt_si
    mass = ph.rho_s * math.pi * ph.d_mean**2 / 4  # mean grain, per unit depth
    t_c = ct.contact_duration(m.stiffness_ratio * ph.sigma_s, 0.5 * mass, m.restitution)
    n_sub = max(1, math.ceil(dt / (DEFAULT_DT_FRACTION * t_c)))
    strain = run.planned_strain
    steps = int(math.ceil(strain / (ph.gamma_dot * dt)))
    seconds = cost.lattice_seconds(nx * ny, steps, coupled=True)
    most = seconds * run.max_strain / strain
    return "\n".join([
        f"shear_cell {case.key}: {case.setup.n_grains} grains, d/dx = "
        f"{case.resolution.d_over_dx:g}, cell {case.setup.length_x_d:g} d long, fluid "
        f"{height:.4g} m high (column ~{column:.4g} m"
        + ("" if phi0 is None else f", stretched to the start Phi = {phi0:.4f} of eq. 3") + ")",
        f"lattice: {nx} x {ny} nodes, dx = {lat.units.dx_si:.4g} m, dt = {dt:.4g} s, tau = "
        f"{lat.tau:.4f}, Mach = {lat.mach:.4f}",
        "margins: " + ", ".join(f"{k} = {v:.4g}" for k, v in lat.margins.items()),
        f"DEM: ~{n_sub} sub-steps per lattice step (t_c = {t_c:.4g} s of two mean grains)",
        f"run: {strain:g} strain = {steps} lattice steps (longer, up to {run.max_strain:g} "
        f"strain, until steady); estimated cost ~{seconds:.3g} s (at most ~{most:.3g} s) on one "
        f"core ({cost.rates_text()})"])
