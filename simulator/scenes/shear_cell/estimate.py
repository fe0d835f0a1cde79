"""What a shear-cell run would do, without compacting or running: ``python -m simulator check``;
and, asked for (``check --time-steps``), the case built and its own step timed."""
from __future__ import annotations

import math
import time

import numba
import numpy as np

from simulator import runner
from simulator.coupling import step as coupled
from simulator.coupling.boundary import Boundary
from simulator.dem import contacts as ct
from simulator.dem.integrate import DEFAULT_DT_FRACTION
from simulator.dem.particles import FREE
from simulator.laps import Laps
from simulator.lbm import fields
from simulator.scenes import cost
from simulator.scenes.shear_cell import measure
from simulator.scenes.shear_cell.plan import (Cell, build, plan_lattice, planned_column_height,
                                              start_phi)
from simulator.scenes.shear_cell.settings import Case

#: lattice steps run before the timed ones (the kernels' first calls load or compile them)
WARM_UP_STEPS = 20


def planned_steps(case: Case, dt_s: float) -> int:
    """Lattice steps of the planned strain at the time step ``dt_s``."""
    return int(math.ceil(case.run.planned_strain / (case.physical.gamma_dot * dt_s)))


def preview(case: Case) -> dict:
    """Lattice, margins, DEM sub-steps and an estimated cost, as numbers (SI); raises the
    refusal (StabilityError) when the case is outside the window.

    The column height is :func:`planned_column_height` (``run`` uses the compacted or
    stretched height, a few percent different); the cost uses the measured coupled rate of
    :mod:`simulator.scenes.cost` at the case's d/dx and boundary (DEM included)."""
    ph, m, run = case.physical, case.material, case.run
    phi0, column = start_phi(case), planned_column_height(case)
    lat, ny, nx, height = plan_lattice(case, column)
    dt = lat.units.dt_si
    mass = ph.rho_s * math.pi * ph.d_mean**2 / 4  # mean grain, per unit depth
    t_c = ct.contact_duration(m.stiffness_ratio * ph.sigma_s, 0.5 * mass, m.restitution)
    steps = planned_steps(case, dt)
    seconds = cost.lattice_seconds(nx * ny, steps, coupled=True,
                                   d_over_dx=case.resolution.d_over_dx,
                                   interpolated=case.resolution.boundary is Boundary.INTERPOLATED)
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


def sheared_start(cell: Cell) -> tuple[coupled.Coupling, coupled.CoupledState]:
    """The built cell as if shearing at full rate: the drive past its ramp, and the fluid and
    the free grains given the imposed Couette profile u(y) = gamma_dot (y - y_ref), so that
    grains cross nodes (and the move relists them) about as often as in the sheared state
    rather than at the rest the compaction leaves them in. Only for timing: not a start of a
    run (the fluid's density and stresses are not the flow's)."""
    c, s, drive = cell.coupling, cell.state, cell.drive
    full = max(drive.ramp_strain, 0.0)
    c = drive.apply(c, s, full)
    p = s.dem.particles
    free = p.kind == FREE
    p.vel[free, 0] = drive.velocity(full, p.pos[free, 1])
    p.vel[free, 1] = 0.0
    s.vel_start_si[:] = p.vel  # no acceleration in transit from the rest it replaced
    s.vel_before_si[:] = p.vel
    ny, nx = cell.shape
    y_si = (np.arange(ny) + 0.5) * c.units.dx_si
    ux = c.units.velocity_lu(drive.velocity(full, y_si))
    interior = fields.equilibrium(np.ones((ny, nx)), np.repeat(ux[:, None], nx, axis=1),
                                  np.zeros((ny, nx)))
    s.fluid.f[:, 1:ny + 1, 1:nx + 1] = interior
    return c, s


def timed(case: Case, steps: int, progress=None) -> dict:
    """The case's own coupled step timed on this machine, with the threads Numba has: the cell
    built as ``run`` builds it (the compaction timed on its own), started as if shearing
    (:func:`sheared_start`), ``WARM_UP_STEPS`` steps, then ``steps`` steps timed; the run's
    cost from that rate over the planned strain on the built lattice, the rate in MLUPS, and
    the milliseconds per step of each part of the step (:mod:`simulator.laps`)."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps={steps!r} must be a whole number >= 1 (the lattice steps to "
                         "time, e.g. 1000)")
    t0 = time.perf_counter()
    cell = build(case, progress)
    t_build = time.perf_counter() - t0
    c, s = sheared_start(cell)
    s = coupled.advance(c, s, WARM_UP_STEPS)
    laps = Laps()
    t0 = time.perf_counter()
    laps.start()
    coupled.advance(c, s, steps, lap=laps)
    per_step = (time.perf_counter() - t0) / steps
    ny, nx = cell.shape
    dt = cell.lattice.units.dt_si  # of the built column's lattice, not the planned one's
    planned, run = planned_steps(case, dt), case.run
    return dict(case=case.key, nx=nx, ny=ny, dt_s=dt, threads=numba.get_num_threads(),
                timed_steps=steps, build_s=t_build, step_s=per_step,
                parts_ms={part: 1e3 * t / steps for part, t in laps.seconds.items()},
                mlups=nx * ny / per_step / 1e6, planned_lattice_steps=planned,
                estimated_s=per_step * planned,
                estimated_s_at_most=per_step * planned * run.max_strain / run.planned_strain)


def timed_check(case: Case, steps: int, progress=None) -> tuple[dict, str]:
    """:func:`timed`, and the line ``check --time-steps`` prints."""
    t = timed(case, steps, progress)
    return t, (f"timed: {t['timed_steps']} lattice steps of {t['nx']} x {t['ny']} on "
               f"{t['threads']} thread(s): {1e3 * t['step_s']:.4g} ms per step "
               f"({t['mlups']:.4g} MLUPS; built and compacted in {t['build_s']:.3g} s); the "
               f"planned run ~{t['estimated_s']:.3g} s (at most ~{t['estimated_s_at_most']:.3g} "
               "s) at this rate; ms per step: "
               + ", ".join(f"{part} {ms:.3g}" for part, ms in t["parts_ms"].items()))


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
