"""Dry plane shear: grains between a fixed rough bottom and a rough top wall that confines at
sigma_s and translates at an imposed velocity (no fluid; no lattice is allocated).

Run: ``python -m simulator run scene.yaml --out DIR`` with ``scene: dry_shear`` and the keys of
:class:`Config`. Writes DIR/timeseries.nc (one sample per ``sample_strain`` of shear),
DIR/steady.nc (means, _std, _sem over the detected steady window; layout of
``simulator.analysis.layout``) and DIR/run.json. The measurements are those of every shear scene
(:mod:`simulator.diagnostics.granular`), the steady window and homogeneity test those of
:mod:`simulator.diagnostics.steady`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import xarray as xr

from simulator import io, rheology
from simulator.config import described, from_mapping, to_mapping
from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.dem.integrate import DEFAULT_DT_FRACTION, advance
from simulator.dem.prepare import compact, shear_cell
from simulator.diagnostics import granular, packing, steady
from simulator.scenes.interface import Scene, to_stderr

#: name -> (units, long_name) of the sampled quantities
QUANTITIES = granular.QUANTITIES


@dataclass(frozen=True)
class Config:
    """Dry plane shear at imposed sigma_s and top-wall velocity."""

    n_grains: int = described(400, "number of free grains")
    length_x_d: float = described(20.0, "periodic cell length in mean diameters")
    d_mean: float = described(2.5e-3, "mean grain diameter d [m] (dmin = 0.6 dmax)")
    rho_s: float = described(2600.0, "grain density [kg m-3]")
    sigma_s: float = described(100.0, "confining stress of the top wall [Pa]")
    stiffness_ratio: float = described(1000.0, "kn / sigma_s (overlaps ~ d sigma_s / kn)")
    restitution: float = described(0.5, "normal restitution coefficient e in (0, 1]")
    mu_s: float = described(0.4, "grain-grain friction coefficient")
    mu_wall: float = described(0.4, "friction between free grains and the glued wall grains")
    zeta_t: float = described(1.0, "tangential damping ratio, gamma_t = 2 zeta_t (m_eff kn)^(1/2), "
                       "of the regularized Coulomb law (A10)")
    kt_ratio: float = described(ct.DEFAULT_KT_RATIO, "tangential spring stiffness kt / kn (contact "
                         "history, Cundall-Strack); 0 is the paper's law A10 without spring, "
                         "which mobilizes too little friction in slow flows")
    inertial_number: float | None = described(None, "target I: sets the wall speed U = I H (sigma_s/"
                                       "rho_s)^(1/2) / d; give this or wall_velocity")
    wall_velocity: float | None = described(None, "top wall velocity U [m s-1]")
    strain: float = described(5.0, "total shear strain U t / H after compaction")
    sample_strain: float = described(0.01, "strain between two samples of the time series")
    dt_fraction: float = described(DEFAULT_DT_FRACTION, "time step as a fraction of t_c = pi/omega'")
    excluded_layers: int = described(packing.EXCLUDED_LAYERS, "grain layers excluded next to each wall")
    compaction_tol: float = described(1e-4, "agitation (as an inertial number) ending compaction")
    seed: int = described(0, "random seed of the packing")
    case: str = described("dry_shear", "case name written to the outputs")

    def __post_init__(self):
        positive = ("n_grains", "length_x_d", "d_mean", "rho_s", "sigma_s", "stiffness_ratio",
                    "strain", "sample_strain", "dt_fraction", "compaction_tol", "zeta_t")
        for key in positive:
            if not getattr(self, key) > 0:
                raise ValueError(f"key {key!r} must be > 0 (got {getattr(self, key)})")
        if not 0 < self.restitution <= 1:
            raise ValueError(f"key 'restitution' must lie in (0, 1] (got {self.restitution})")
        for key in ("mu_s", "mu_wall", "kt_ratio"):
            if not getattr(self, key) >= 0:
                raise ValueError(f"key {key!r} must be >= 0 (got {getattr(self, key)})")
        if (self.inertial_number is None) == (self.wall_velocity is None):
            raise ValueError("give exactly one of the keys 'inertial_number' and 'wall_velocity'")
        if self.excluded_layers < 0:
            raise ValueError(f"key 'excluded_layers' must be >= 0 (got {self.excluded_layers})")


def build(cfg: Config):
    """Shear cell, compacted under sigma_s; returns (cell, system, compaction steps)."""
    kn = cfg.stiffness_ratio * cfg.sigma_s
    wall_law = ct.PairLaw(kn, cfg.restitution, cfg.mu_wall, cfg.zeta_t, cfg.kt_ratio)
    law = ct.law_table(ct.PairLaw(kn, cfg.restitution, cfg.mu_s, cfg.zeta_t, cfg.kt_ratio),
                       bottom=wall_law, top=wall_law)
    cell = shear_cell(cfg.n_grains, cfg.length_x_d * cfg.d_mean, cfg.d_mean, cfg.rho_s, law,
                      cfg.sigma_s, np.random.default_rng(cfg.seed), top=wl.MODE_ROUGH,
                      dt_fraction=cfg.dt_fraction)
    # the compaction budget is a physical time: scale the step budget with the step size
    budget = int(2_000_000 * DEFAULT_DT_FRACTION / cfg.dt_fraction)
    s, steps = compact(cell, tol_inertial=cfg.compaction_tol, max_steps=budget)
    return cell, s, steps


def _case_attrs(cfg: Config, gamma_imposed: float) -> dict:
    return dict(case=cfg.case, group="dry", eta_f=0.0, gamma_dot_imposed=gamma_imposed,
                sigma_s=cfg.sigma_s, density_ratio=math.inf, rho_f=0.0, rho_s=cfg.rho_s,
                d_mean=cfg.d_mean, scene="dry_shear")


def steady_rule(cfg: Config) -> steady.SteadyRule:
    """mu and Phi steady from any start on: a dry cell starts sheared at its imposed rate."""
    return steady.SteadyRule(("mu", "phi"), skip_strain=0.0, min_span_strain=0.0,
                             sample_strain=cfg.sample_strain)


def steady_dataset(ts: dict[str, np.ndarray], cfg: Config, gamma_imposed: float,
                   costs: dict) -> tuple[xr.Dataset, dict]:
    """Steady-state statistics of a time series (:func:`steady_rule`), the flags, eq. (B5)'s
    relative error and the run's costs (name -> (value, units, long_name))."""
    start, is_steady = steady_rule(cfg).averaging_start(ts)
    stats = steady.window_statistics(ts, QUANTITIES, start)
    # I from the window means: a per-sample |gamma_dot| is biased by noise at low I
    (gd, _, gd_sem), (sn, _, sn_sem) = stats["gamma_dot"], stats["sigma_n"]
    i_mean = float(rheology.inertial_number(gd, sn, cfg.d_mean, cfg.rho_s))
    rel = math.hypot(gd_sem / gd, 0.5 * sn_sem / sn)
    stats["I"] = (i_mean, stats["I"][1], abs(i_mean) * rel)
    extra = {
        **steady.window_flags(ts, start, is_steady),
        "b5_relative_error": (stats["mu_b5"][0] / stats["q_over_p"][0] - 1, "1",
                              "(a_c+a_n+a_t)/2 over q/p, minus 1 (eq. B5)"),
        **costs,
    }
    return io.statistics_dataset(stats, QUANTITIES, extra, _case_attrs(cfg, gamma_imposed),
                                 (float(ts["time"][start]), float(ts["time"][-1])))


def run(cfg: Config, out_dir: str | Path, progress=to_stderr) -> dict:
    """Compact, shear to ``strain``, sample, and write the outputs; returns the run record."""
    out_dir = Path(out_dir)
    t_start = time.perf_counter()
    cell, s, compaction_steps = build(cfg)
    cv = granular.control_volume(s, cfg.d_mean, cfg.excluded_layers)  # refuse early
    y_b, y_t = granular.wall_surfaces(s)
    gap = y_t - y_b
    if cfg.wall_velocity is not None:
        u_wall = cfg.wall_velocity
    else:
        u_wall = gap * float(rheology.shear_rate_at_inertial_number(
            cfg.inertial_number, cfg.sigma_s, cfg.d_mean, cfg.rho_s))
    s.wall.set_velocity_x(u_wall)
    gamma_imposed = u_wall / gap
    n_samples = max(int(round(cfg.strain / cfg.sample_strain)), 1)
    steps_per_sample = max(int(round(cfg.sample_strain / (gamma_imposed * s.dt_si))), 1)
    n_slices = max(int(round((cv.y1 - cv.y0) / cfg.d_mean)), 3)
    progress(f"dry_shear {cfg.case}: {s.particles.n} grains, dt = {s.dt_si:.3e} s, "
             f"U = {u_wall:.4e} m/s, {n_samples} samples x {steps_per_sample} steps")
    rows = []
    t0 = time.perf_counter()
    steps0 = s.steps
    for k in range(n_samples):
        s = advance(s, steps_per_sample)
        row = granular.sample(s, cfg.d_mean, cfg.rho_s, cfg.excluded_layers)
        row["profile_u"] = granular.profile_on_slices(
            s, granular.control_volume(s, cfg.d_mean, cfg.excluded_layers), n_slices)
        row["time"] = s.time
        row["strain"] = (k + 1) * steps_per_sample * s.dt_si * gamma_imposed
        rows.append(row)
        if (k + 1) % max(n_samples // 10, 1) == 0:
            el = time.perf_counter() - t0
            progress(f"  strain {row['strain']:.2f}/{cfg.strain}  mu {row['mu']:.3f}  "
                     f"phi {row['phi']:.4f}  ETA {el / (k + 1) * (n_samples - k - 1):.0f} s")
    shear_wall = time.perf_counter() - t0
    ts = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    wall_time = time.perf_counter() - t_start
    n_free = int(np.sum(s.particles.free))
    shear_steps = s.steps - steps0
    costs = {"wall_time": (wall_time, "s", "run wall-clock time"),
             "dem_steps": (s.steps, "1", "DEM steps taken (compaction included)"),
             "lbm_steps": (0, "1", "lattice Boltzmann steps taken"),
             "particle_steps_per_s": (n_free * shear_steps / shear_wall, "s-1",
                                      "free-grain steps per second of wall time while shearing")}
    steady_ds, summary = steady_dataset(ts, cfg, gamma_imposed, costs)
    t_ds = io.series_dataset(ts, QUANTITIES, _case_attrs(cfg, gamma_imposed), "shear strain U t / H")
    io.add_profile(t_ds, ts["profile_u"], "mean x-velocity of the free grains per slice")
    h = io.case_hash(to_mapping(cfg, only_changed=False))
    io.write_netcdf(t_ds, out_dir / "timeseries.nc", h)
    io.write_netcdf(steady_ds, out_dir / "steady.nc", h)
    record = dict(config=to_mapping(cfg, only_changed=False), case_hash=h, dt_si=s.dt_si,
                  wall_velocity=u_wall, gap=gap, compaction_steps=compaction_steps,
                  shear_steps=shear_steps, wall_time=wall_time, summary=summary)
    io.write_json(record, out_dir / "run.json")
    progress(f"  done in {wall_time:.1f} s: mu = {summary['mu']:.4f} +- {summary['mu_sem']:.4f},"
             f" phi = {summary['phi']:.4f} +- {summary['phi_sem']:.4f}, I = {summary['I']:.3e}")
    return record


def check(cfg: Config) -> str:
    """The DEM step and run length of a dry cell, without compacting or running."""
    kn = cfg.stiffness_ratio * cfg.sigma_s
    mass = cfg.rho_s * math.pi * cfg.d_mean**2 / 4  # mean grain, per unit depth
    t_c = ct.contact_duration(kn, 0.5 * mass, cfg.restitution)
    return (f"dry_shear {cfg.case}: {cfg.n_grains} grains, cell {cfg.length_x_d:g} d long, DEM "
            f"step {cfg.dt_fraction:g} t_c = {cfg.dt_fraction * t_c:.4g} s (t_c = {t_c:.4g} s of "
            f"two mean grains), {cfg.strain:g} strain after compaction; no lattice")


SCENE = Scene(name="dry_shear", load=partial(from_mapping, Config), check=check, run=run,
              resumable=False, outputs=("timeseries.nc", "steady.nc", "run.json"))
