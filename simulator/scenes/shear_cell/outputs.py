"""The shear cell's files: timeseries.nc, steady.nc and run.json of a finished run, or
failure.json of a run a guard stopped.

Steady state (:func:`steady_rule`): after ramp and transient, the earliest window over which
mu, Phi, sigma_n and the top-wall height are all steady (:mod:`simulator.diagnostics.steady`),
spanning at least ``run.averaging_strain``; statistics over it with block-averaged sem. A run
without one is averaged over the last half of its record and flagged ``steady = 0`` (the fits
leave it out).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import simulator
from simulator import io
from simulator.diagnostics import steady
from simulator.scenes.shear_cell import plan
from simulator.scenes.shear_cell.measure import MONITOR, QUANTITIES, monitor_record
from simulator.scenes.shear_cell.plan import Cell
from simulator.scenes.shear_cell.settings import Case

#: the series whose steadiness the steady-state test checks: the granular state (mu, Phi), the
#: load on the skeleton (sigma_n: it carries the pore suction of a dilating packing) and the
#: column height (it keeps rising while the packing dilates, also outside the control volume)
STEADY_SERIES = ("mu", "phi", "sigma_n", "wall_height")


def steady_rule(case: Case) -> steady.SteadyRule:
    run = case.run
    return steady.SteadyRule(STEADY_SERIES, skip_strain=run.ramp_strain + run.transient_strain,
                             min_span_strain=run.averaging_strain, sample_strain=run.sample_strain)


def case_attrs(case: Case) -> dict:
    """The global attributes of both netCDF files: the control values and every setting."""
    ph = case.physical
    return dict(case=case.key, group=ph.group, eta_f=ph.eta_f, gamma_dot_imposed=ph.gamma_dot,
                sigma_s=ph.sigma_s, density_ratio=ph.density_ratio, rho_f=ph.rho_f, rho_s=ph.rho_s,
                d_mean=ph.d_mean, scene="shear_cell", **case.settings_attrs())


def steady_dataset(ts: dict, case: Case, start_state: dict, costs: dict):
    """(steady.nc dataset, summary): means, _std, _sem over the steady window, the flags, how
    fast the steady series still drift over it, the start state and the run's costs (name ->
    (value, units, long_name))."""
    start, is_steady = steady_rule(case).averaging_start(ts)
    target = plan.start_phi(case)
    extra = {**steady.window_flags(ts, start, is_steady),
             **steady.window_drifts(ts, {k: QUANTITIES[k] for k in STEADY_SERIES}, start),
             "end_strain": (float(ts["strain"][-1]), "1", "strain sheared (the last sample)"),
             "phi_start": (start_state["phi_start"], "1", "packing fraction of the control "
                           "volume when the shear starts"),
             "phi_start_target": (np.nan if target is None else target, "1", "packing fraction "
                                  "the start was stretched to (eq. 3 with the set-up's start "
                                  "constants; NaN for the compacted start)"),
             **costs}
    stats = steady.window_statistics(ts, QUANTITIES, start)
    return io.statistics_dataset(stats, QUANTITIES, extra, case_attrs(case),
                                 (float(ts["time"][start]), float(ts["time"][-1])))


def fingerprint(case: Case) -> str:
    """What a checkpoint must match to be resumed, and what run.json records so that complete
    results are known for the run's: the case hash and the package version."""
    return f"{io.case_hash(case.to_mapping())}-{simulator.__version__}"


def write_results(cell: Cell, start: dict, rows: tuple, lbm_steps: int, segments: list,
                  out_dir: Path) -> dict:
    """Write the three result files of a finished run; returns the run record. The wall time
    and the shearing time add up over the ``segments`` (:class:`simulator.runner.Segment`) of
    a resumed run."""
    case = cell.case
    wall_s = sum(seg.wall_s for seg in segments)
    shear_wall_s = sum(seg.stepping_s for seg in segments)
    h = io.case_hash(case.to_mapping())
    ts = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    ny, nx = cell.shape
    costs = {"wall_time": (wall_s, "s", "run wall-clock time (summed over the segments of a "
                                        "resumed run)"),
             "lbm_steps": (lbm_steps, "1", "lattice Boltzmann steps taken"),
             "dem_steps": (lbm_steps * cell.coupling.n_sub + cell.compaction_steps, "1",
                           "DEM steps taken (compaction included)"),
             "mlups": (nx * ny * lbm_steps / shear_wall_s / 1e6, "1",
                       "million lattice-node updates per second while shearing")}
    steady_ds, summary = steady_dataset(ts, case, start, costs)
    t_ds = io.series_dataset(ts, QUANTITIES, case_attrs(case), "imposed shear strain gamma_dot t")
    io.add_profile(t_ds, ts["profile_u"], "mean x-velocity of the free grains per slice")
    io.add_series(t_ds, ts, MONITOR)
    io.write_netcdf(t_ds, out_dir / "timeseries.nc", h)
    io.write_netcdf(steady_ds, out_dir / "steady.nc", h)
    lat = cell.lattice
    record = dict(case=case.key, case_hash=h, simulator_version=simulator.__version__,
                  fingerprint=fingerprint(case), case_file=case.to_mapping(),
                  lattice=dict(nx=nx, ny=ny, tau=lat.tau, mach=lat.mach, dx_si=lat.units.dx_si,
                               dt_si=lat.units.dt_si),
                  margins=lat.margins, n_sub=cell.coupling.n_sub, lbm_steps=lbm_steps,
                  wall_time=wall_s, mlups=costs["mlups"][0], summary=summary,
                  segments=[dict(samples_from=seg.steps_from, samples_to=seg.steps_to,
                                 wall_s=seg.wall_s, stepping_s=seg.stepping_s, ended=seg.ended)
                            for seg in segments],
                  monitor=monitor_record(cell, start, rows, shear_wall_s))
    io.write_json(record, out_dir / "run.json")
    return record


def write_failure(cell: Cell, start: dict, t_run: float, out_dir: Path, rows: tuple,
                  err: Exception) -> None:
    """failure.json of a run a guard stopped: the monitor's record up to the last sample, so that
    a stopped run is a record, never a silent hole."""
    rec = monitor_record(cell, start, rows, time.perf_counter() - t_run)
    io.write_json(dict(case=cell.case.key, case_hash=io.case_hash(cell.case.to_mapping()),
                       error=type(err).__name__, message=str(err), monitor=rec),
                  out_dir / "failure.json")
