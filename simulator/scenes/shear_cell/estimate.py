"""What a shear-cell run would do, without compacting or running: ``python -m simulator check``."""
from __future__ import annotations

import math

from simulator import runner
from simulator.dem import contacts as ct
from simulator.dem.integrate import DEFAULT_DT_FRACTION
from simulator.scenes import cost
from simulator.scenes.shear_cell import measure
from simulator.scenes.shear_cell.plan import Cell, plan_lattice, planned_column_height, start_phi
from simulator.scenes.shear_cell.settings import Case


def preview(case: Case) -> dict:
    """Lattice, margins, DEM sub-steps and an estimated cost, as numbers (SI); raises the
    refusal (StabilityError) when the case is outside the window.

    The column height is :func:`planned_column_height` (``run`` uses the compacted or
    stretched height, a few percent different); the cost uses the coupled rate of
    :mod:`simulator.scenes.cost` (DEM included)."""
    ph, m, run = case.physical, case.material, case.run
    phi0, column = start_phi(case), planned_column_height(case)
    lat, ny, nx, height = plan_lattice(case, column)
    dt = lat.units.dt_si
    mass = ph.rho_s * math.pi * ph.d_mean**2 / 4  # mean grain, per unit depth
    t_c = ct.contact_duration(m.stiffness_ratio * ph.sigma_s, 0.5 * mass, m.restitution)
    steps = int(math.ceil(run.planned_strain / (ph.gamma_dot * dt)))
    seconds = cost.lattice_seconds(nx * ny, steps, coupled=True)
    return dict(scene="shear_cell", case=case.key, n_grains=case.setup.n_grains,
                d_over_dx=case.resolution.d_over_dx, length_x_d=case.setup.length_x_d,
                fluid_height_m=height, column_height_m=column, start_phi=phi0, nx=nx, ny=ny,
                dx_m=lat.units.dx_si, dt_s=dt, tau=lat.tau, mach=lat.mach, margins=lat.margins,
                dem_substeps=max(1, math.ceil(dt / (DEFAULT_DT_FRACTION * t_c))),
                contact_time_s=t_c, planned_strain=run.planned_strain,
                planned_lattice_steps=steps, max_strain=run.max_strain,
                estimated_one_core_s=seconds,
                estimated_one_core_s_at_most=seconds * run.max_strain / run.planned_strain)


def check(case: Case) -> str:
    """:func:`preview` as text."""
    p = preview(case)
    return "\n".join([
        f"shear_cell {p['case']}: {p['n_grains']} grains, d/dx = {p['d_over_dx']:g}, cell "
        f"{p['length_x_d']:g} d long, fluid {p['fluid_height_m']:.4g} m high (column "
        f"~{p['column_height_m']:.4g} m"
        + ("" if p["start_phi"] is None else f", stretched to the start Phi = {p['start_phi']:.4f} of eq. 3")
        + ")",
        f"lattice: {p['nx']} x {p['ny']} nodes, dx = {p['dx_m']:.4g} m, dt = {p['dt_s']:.4g} s, "
        f"tau = {p['tau']:.4f}, Mach = {p['mach']:.4f}",
        "margins: " + ", ".join(f"{k} = {v:.4g}" for k, v in p["margins"].items()),
        f"DEM: ~{p['dem_substeps']} sub-steps per lattice step (t_c = {p['contact_time_s']:.4g} s "
        "of two mean grains)",
        f"run: {p['planned_strain']:g} strain = {p['planned_lattice_steps']} lattice steps (longer, "
        f"up to {p['max_strain']:g} strain, until steady); estimated cost "
        f"~{p['estimated_one_core_s']:.3g} s (at most ~{p['estimated_one_core_s_at_most']:.3g} s) "
        f"on one core ({cost.rates_text()})"])


def output_bytes(cell: Cell) -> int:
    """About the most a run of ``cell`` has on disk at once: its checkpoint twice (a new one is
    written beside the old before replacing it), the snapshots (each no larger than the state)
    and the time series (one row of samples per sample)."""
    state = runner.state_bytes((cell.coupling, cell.state))
    run = cell.case.run
    snapshots = 1 + (0 if run.snapshot_strain is None else
                     int(run.max_strain / run.snapshot_strain) + 1)
    row_bytes = 8 * (len(measure.QUANTITIES) + len(measure.MONITOR) + 8 + cell.n_slices)
    return 2 * state + snapshots * state + 3 * cell.n_samples * row_bytes  # rows: 2 checkpoints, 1 series
