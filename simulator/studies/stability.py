"""Stiff and extreme shear cells (issue 7, ``snakemake stability``): run, or refused up front.

Every case of :data:`CASES` is a small shear cell (:data:`BASE`: 120 grains, 10 d long,
d/dx = 8, the campaign's resolution, 1.5 strains) with one extreme value of the paper's ranges
or of the numerics: kappa = kn/sigma_s from 1e3 to 1e6; eta_f = 2500 eta_w at 0.28 s-1 (tau at
tau_max); water at 5.6 s-1 and sigma_s = 20 Pa (tau near 0.5: refused at d/dx = 8, run on a
thinner cell just above the d/dx its refusal names, tau = 0.505), and water at 1.2 s-1 where
tau = 0.505 at d/dx = 8; light grains r = 0.5; sigma_s = 20 and 120 Pa; restitution 0.05 and
0.99; the moderately viscous fluid at tau ~ 0.6 where the solid Mach bound binds; and three
cases with a gap between touching grains of one node or less (the paper's rule at the
campaign's resolution).

A case ends in one of three ways, each a row of the table:

- ``ok``: it ran; the row has the run's records
  (:func:`simulator.scenes.shear_cell.measure.monitor_record`);
- ``refused``: :class:`simulator.units.StabilityError` before any step, the message names the
  bound it violates and the smallest fix;
- ``failed``: a run-time guard stopped it: the fluid monitor (NaN, density, Mach;
  :class:`simulator.lbm.monitor.InstabilityError`) or the grain-speed guard
  (:class:`simulator.coupling.step.GrainInstabilityError`); the row has the message and the
  records up to the last sample.

Columns (:data:`COLUMNS`): mass drift (fluid mass at fixed node count, see
:func:`~simulator.scenes.shear_cell.measure.monitor_record`), maximum overlap / d, maximum fluid and
grain Mach number (sampled every ``sample_strain``), the lattice tau (constant in a run, so it
is the minimum), the energy balance (:func:`energy_balance`), the time per strain, and
``finite``: 1 if every recorded value and every steady statistic is finite. Which guard catches
which instability, and the fast test that proves it: ``workflow/report/stability.rst``.
"""
from __future__ import annotations

import contextlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from simulator import io, units
from simulator.cases import write_case_file
from simulator.coupling.step import GUARD_ERRORS, GrainInstabilityError
from simulator.lbm.monitor import InstabilityError
from simulator.scenes import shear_cell
from simulator.scenes.shear_cell.measure import QUANTITIES
from simulator.scenes.shear_cell.settings import KINDS, Case, case_from_mapping
from simulator.threads import RULE_THREADS, use_threads

#: The small cell every case starts from (what each case changes is in its own entry). The
#: fluid Mach bound is the stability window's own (units.MACH_MAX), not the campaign's
#: accuracy choice (0.03, from the convergence study), so that the cases probe the window's
#: edges; the gap and the solid bound are the defaults. Every case runs the same 1.5 strain
#: (max_strain = the planned length): the study is about the guards, not the steady state.
BASE = {"physical": {"eta_f": 0.1, "gamma_dot": 1.0, "sigma_s": 50.0, "density_ratio": 2.5,
                     "group": "stability"},
        "setup": {"n_grains": 120, "length_x_d": 10.0},
        "resolution": {"d_over_dx": 8.0, "mach_max": units.MACH_MAX},
        "run": {"excluded_layers": 2, "ramp_strain": 0.2, "transient_strain": 0.3,
                "averaging_strain": 1.0, "sample_strain": 0.05, "max_strain": 1.5}}


@dataclass(frozen=True)
class StabilityCase:
    """One row of the study: a name, what it probes, and its changes to :data:`BASE`."""

    name: str
    probes: str
    physical: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)  # kind -> changed keys (settings.KINDS)

    def case(self) -> Case:
        blocks = {kind: {**BASE.get(kind, {}), **self.settings.get(kind, {})} for kind in KINDS}
        return case_from_mapping({"physical": {**BASE["physical"], **self.physical}, **blocks})


WATER_FAST = {"eta_f": 1e-3, "gamma_dot": 5.6, "sigma_s": 20.0}
CASES = (
    StabilityCase("kappa_1e3", "stiffness kappa = kn/sigma_s = 1e3 (the default)",
                  settings={"material": {"stiffness_ratio": 1e3}}),
    StabilityCase("kappa_1e4", "stiffness kappa = 1e4",
                  settings={"material": {"stiffness_ratio": 1e4}}),
    StabilityCase("kappa_1e5", "stiffness kappa = 1e5",
                  settings={"material": {"stiffness_ratio": 1e5}}),
    StabilityCase("kappa_1e6", "stiffness kappa = 1e6 (DEM sub-steps ~ kappa^1/2)",
                  settings={"material": {"stiffness_ratio": 1e6}}),
    StabilityCase("viscous_2500w", "eta_f = 2500 eta_w at 0.28 s-1: tau at tau_max",
                  physical={"eta_f": 2.5, "gamma_dot": 0.28}),
    StabilityCase("water_fast_coarse", "water at 5.6 s-1, sigma_s = 20 Pa, d/dx = 8: tau below "
                  "tau_min at the Mach bounds", physical=WATER_FAST),
    StabilityCase("water_fast_fine", "water at 5.6 s-1, sigma_s = 20 Pa, thinner cell (48 grains, "
                  "8 d) at d/dx = 29, just above the 28.3 its refusal names: tau close to tau_min",
                  physical=WATER_FAST,
                  settings={"resolution": {"d_over_dx": 29.0},
                            "setup": {"n_grains": 48, "length_x_d": 8.0}}),
    StabilityCase("water_tau_min", "water at 1.2 s-1, sigma_s = 20 Pa, d/dx = 8: tau = 0.5054",
                  physical={**WATER_FAST, "gamma_dot": 1.2}),
    StabilityCase("tau_0.6", "eta_f = 10 eta_w at 1.1 s-1: tau ~ 0.6, the solid Mach bound "
                  "binds", physical={"eta_f": 0.01, "gamma_dot": 1.1}),
    StabilityCase("light_r0.5", "light grains r = rho_s/rho_f = 0.5 (added mass)",
                  physical={"density_ratio": 0.5}),
    StabilityCase("sigma_20", "lowest confining stress sigma_s = 20 Pa", physical={"sigma_s": 20.0}),
    StabilityCase("sigma_120", "highest confining stress sigma_s = 120 Pa",
                  physical={"sigma_s": 120.0}),
    StabilityCase("e_0.05", "restitution near 0 (nearly critical damping)",
                  settings={"material": {"restitution": 0.05}}),
    StabilityCase("e_0.99", "restitution near 1 (nearly elastic)",
                  settings={"material": {"restitution": 0.99}}),
    StabilityCase("sigma_120_gap_1_node", "sigma_s = 120 Pa with a one-node gap (gap_d = 0.125 at "
                  "d/dx = 8)",
                  physical={"sigma_s": 120.0}, settings={"resolution": {"gap_d": 0.125}}),
    StabilityCase("water_tau_min_gap_1_node", "water_tau_min with a one-node gap (gap_d = 1/8)",
                  physical={**WATER_FAST, "gamma_dot": 1.2},
                  settings={"resolution": {"gap_d": 1 / 8}}),
    StabilityCase("gap_0.75_node", "restitution 0.99 at d/dx = 6 with gap_d = 0.125: 0.75 node, "
                  "near the smallest gap the mapping allows",
                  settings={"material": {"restitution": 0.99},
                            "resolution": {"d_over_dx": 6.0, "gap_d": 0.125}}),
)
BY_NAME = {c.name: c for c in CASES}

#: column -> (units, long_name) of the table (table.csv, table.nc)
COLUMNS = {
    "status": ("", "ok (ran), refused (before any step) or failed (stopped by a guard)"),
    "caught_by": ("", "what stopped a case: the stability window (units), the fluid monitor "
                  "or the grain-speed guard; empty if it ran"),
    "tau": ("1", "lattice relaxation time (constant in a run: its minimum)"),
    "d_over_dx": ("1", "resolution d/dx"),
    "n_sub": ("1", "DEM sub-steps per lattice step"),
    "strain": ("1", "strain sheared (to the last sample before a failure)"),
    "mass_drift": ("1", "relative fluid mass drift at fixed node count over the run"),
    "mass_drift_max": ("1", "largest |relative fluid mass drift| over the samples"),
    "overlap_max_d": ("1", "largest contact overlap over d (sampled)"),
    "mach_fluid_max": ("1", "largest fluid Mach number (sampled)"),
    "mach_grain_max": ("1", "largest free-grain Mach number (sampled)"),
    "mach_solid_planned": ("1", "Mach number of the wall layers the lattice was planned for"),
    "rho_dev_max": ("1", "largest |rho/rho_f - 1| (sampled)"),
    "energy_balance": ("1", "bulk dissipation over injected power in steady state "
                       "(energy_balance)"),
    "time_per_strain": ("s", "shearing wall time per unit strain (one core)"),
    "wall_time": ("s", "wall time of the job, build and compaction included"),
    "finite": ("1", "1 if every record and steady statistic is finite, else 0"),
    "exceeded": ("", "the planned bounds a case went past while running (sampled): fluid Mach "
                 "> MACH_MAX, grain Mach > SOLID_MACH_MAX"),
    "message": ("", "the refusal or the guard's message"),
}


def energy_balance(summary: dict, gamma_dot_imposed: float) -> float:
    """Steady-state power balance E = D / P of a shear cell (per unit length of wall):

        P = (sigma_t_wall + sigma_f) gamma_dot_imposed h_w,
        D = (sigma_t + sigma_t^k + sigma_f) gamma_dot h_gap,

    P is the power the drive injects: the rough top wall carries sigma_t_wall (the shear force
    of the grains on its glued layer over its length) and moves at gamma_dot_imposed h_w
    relative to the bottom layer (h_w = ``wall_height``); the fluid boundaries impose the same
    rate on the fluid, whose shear stress is sigma_f (``sigma_fluid_xy``). D is the power the
    bulk dissipates: the total shear stress of the control volume (contacts, velocity
    fluctuations, fluid) times the measured rate, over the gap between the wall surfaces
    (``gap``). In a steady, homogeneous shear all injected power is dissipated in the bulk and
    E = 1; E < 1 measures the power lost in the wall layers the control volume leaves out
    (slip), E > 1 cannot happen in a steady state and flags a wrong stress or rate."""
    s = summary
    injected = (s["sigma_t_wall"] + s["sigma_fluid_xy"]) * gamma_dot_imposed * s["wall_height"]
    dissipated = (s["sigma_t"] + s["sigma_t_kinetic"] + s["sigma_fluid_xy"]) * s["gamma_dot"] * s["gap"]
    return float(dissipated / injected) if injected > 0 else math.nan


def exceeded(row: dict) -> str:
    """The Mach bounds of :mod:`simulator.units` the records went past, as text ('' if none):
    the planned lattice keeps the imposed speeds inside them, the flow need not (pore jets,
    free grains outrunning the walls), and only the guards' looser limits (Mach 0.3, density
    0.1) stop a run; the table says so rather than let it pass silently."""
    checks = (("mach_fluid_max", "fluid Mach", units.MACH_MAX),
              ("mach_grain_max", "grain Mach", units.SOLID_MACH_MAX))
    return "; ".join(f"{label} {row[key]:.3g} > {bound:g}" for key, label, bound in checks
                     if row[key] > bound)


def _finite(values) -> int:
    return int(all(isinstance(v, (int, float)) and math.isfinite(v) for v in values))


def run_case(sc: StabilityCase, out_dir: str | Path) -> dict:
    """Run one case in ``out_dir`` (the shear cell's files, plus case.yaml) and return its row."""
    guards = {InstabilityError: "fluid monitor", GrainInstabilityError: "grain-speed guard"}

    out_dir = Path(out_dir)
    case = sc.case()
    write_case_file(case, out_dir / "case.yaml")
    row = {name: math.nan for name, (u, _) in COLUMNS.items() if u}
    row.update(name=sc.name, probes=sc.probes, status="ok", caught_by="", message="",
               d_over_dx=case.resolution.d_over_dx)
    t0 = time.perf_counter()
    try:
        record = shear_cell.run(case, out_dir)
    except units.StabilityError as err:
        row.update(status="refused", caught_by="stability window (units)", message=str(err),
                   finite=1)
    except GUARD_ERRORS as err:
        guard = guards.get(type(err), type(err).__name__)
        failure = json.loads((out_dir / "failure.json").read_text())
        row.update(failure["monitor"], status="failed", caught_by=guard, message=str(err))
        row["finite"] = _finite(failure["monitor"].values())
    else:
        mon, summary = record["monitor"], record["summary"]
        row.update(mon, n_sub=record["n_sub"],
                   energy_balance=energy_balance(summary, case.physical.gamma_dot))
        row["finite"] = _finite(list(mon.values()) + [summary[k] for k in QUANTITIES])
    row["wall_time"] = time.perf_counter() - t0
    row["exceeded"] = exceeded(row)  # NaN (refused) compares False: nothing exceeded
    return {k: row[k] for k in ("name", "probes", *COLUMNS)}


def run_job(name: str, out_dir: str, row_path: str, log_path: str, threads: int = 1) -> dict:
    """One workflow job: run case ``name``, its output to a log, its row to ``row_path`` (JSON).

    A refused or failed case is a row, not an error: the job succeeds (a bug still raises).
    Numba runs on ``threads`` (the job's share of the cores): left at Numba's default, two jobs
    on 2 cores ran 4 threads and each case ~20x slower (2 instead of 48 MLUPS, measured)."""
    use_threads(threads, name=RULE_THREADS)
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w") as log, contextlib.redirect_stdout(log), \
            contextlib.redirect_stderr(log):
        row = run_case(BY_NAME[name], out_dir)
        print(f"status: {row['status']} {row['message']}".rstrip())
    io.write_json(row, row_path)
    return row


def table(rows: list[dict]) -> xr.Dataset:
    """The stability table as a dataset along ``case`` (units and long names in attributes)."""
    ds = xr.Dataset(coords={"case": io.variable(("case",), [r["name"] for r in rows], "",
                                                "stability case")},
                    attrs={"title": "stability study of the shear cell (issue 7)"})
    ds["probes"] = xr.Variable(("case",), np.array([r["probes"] for r in rows]),
                               attrs={"long_name": "what the case probes"})
    for name, (u, long_name) in COLUMNS.items():
        values = [r[name] for r in rows]
        if u:  # a number
            ds[name] = io.variable(("case",), np.array(values, dtype=float), u, long_name)
        else:  # text: CF gives it no unit
            ds[name] = xr.Variable(("case",), np.array(values, dtype=str),
                                   attrs={"long_name": long_name})
    return ds


def write_table(rows: list[dict], csv_path: str | Path, nc_path: str | Path) -> xr.Dataset:
    ds = table(rows)
    frame = ds.to_dataframe()
    io.write_text(frame.to_csv(float_format="%.4g"), csv_path)
    io.write_netcdf(ds, nc_path)
    return ds
