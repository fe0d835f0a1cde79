"""Dry plane shear: grains between a fixed rough bottom and a rough top wall that confines at
sigma_s and translates at an imposed velocity (no fluid; no lattice is allocated).

Run: ``python -m simulator run scene.yaml --out DIR`` with ``scene: dry_shear`` and the keys of
:class:`Config`. Writes DIR/timeseries.nc (one sample per ``sample_strain`` of shear),
DIR/steady.nc (means, _std, _sem over the detected steady window; layout of
``simulator.analysis.layout``) and DIR/run.json.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from simulator import io
from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.dem.integrate import DEFAULT_DT_FRACTION, DEMSystem, advance
from simulator.dem.prepare import compact, shear_cell
from simulator.diagnostics import fabric, packing, profile, steady, stress
from simulator.scenes.config import described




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
                      cfg.sigma_s, np.random.default_rng(cfg.seed), top=wl.ROUGH,
                      dt_fraction=cfg.dt_fraction)
    # the compaction budget is a physical time: scale the step budget with the step size
    budget = int(2_000_000 * DEFAULT_DT_FRACTION / cfg.dt_fraction)
    s, steps = compact(cell, tol_inertial=cfg.compaction_tol, max_steps=budget)
    return cell, s, steps


def sample(s: DEMSystem, d_mean: float, rho_s: float, layers: int,
           contacts: ct.ContactSet | None = None) -> dict:
    """All granular diagnostics of one snapshot (names of DATA.md where they exist).

    ``contacts``: the snapshot's contact list, if the caller has it already."""
    p = s.particles
    y_b, y_t = packing.wall_surfaces(p, s.wall.y, rough_top=int(s.wall.params[3]) == wl.ROUGH)
    cv = packing.control_volume(y_b, y_t, d_mean, s.length_x, layers)
    c = ct.contact_list(p, s.neighbours, s.law, s.length_x) if contacts is None else contacts
    yc, u = profile.velocity_profile(p, profile.slice_edges(cv, d_mean))
    gdot, u0, r2 = profile.fit_shear_rate(yc, u)
    sig = stress.contact_stress(c, p, cv)
    sig_k = stress.kinetic_stress(p, cv, gdot, u0)
    st, sn, mu = stress.shear_normal(sig)
    stk, snk, _ = stress.shear_normal(sig_k)
    an = fabric.contact_anisotropies(c, fabric.contacts_in_volume(c, p, cv))
    z, zr, rattlers = fabric.coordination(c, p, cv)
    return dict(phi=packing.packing_fraction(p, cv), mu=mu, sigma_t=st, sigma_n=sn,
                sigma_t_kinetic=stk, sigma_n_kinetic=snk,
                sigma_t_wall=-s.wall.state[wl.FX] / s.length_x,
                sigma_n_wall=s.wall.state[wl.FY] / s.length_x,
                q_over_p=stress.q_over_p(sig), gamma_dot=gdot, profile_r2=r2,
                I=profile.inertial_number(gdot, d_mean, rho_s, sn),
                a_c=an["a_c"], a_n=an["a_n"], a_t=an["a_t"], theta_c=an["theta_c"],
                theta_n=an["theta_n"], theta_t=an["theta_t"],
                mu_b5=0.5 * (an["a_c"] + an["a_n"] + an["a_t"]),
                Z=z, Z_no_rattlers=zr, rattler_fraction=rattlers, gap=y_t - y_b,
                cv_height=cv.y1 - cv.y0)


#: name -> (units, long_name) of the sampled quantities
QUANTITIES = {
    "phi": ("1", "packing fraction in the control volume"),
    "mu": ("1", "bulk friction coefficient sigma_t/sigma_n from the granular stress"),
    "sigma_t": ("Pa", "granular shear stress (contacts)"),
    "sigma_n": ("Pa", "granular normal stress (contacts)"),
    "sigma_t_kinetic": ("Pa", "kinetic shear stress of the grain velocity fluctuations"),
    "sigma_n_kinetic": ("Pa", "kinetic normal stress of the grain velocity fluctuations"),
    "sigma_t_wall": ("Pa", "shear stress transmitted to the top wall"),
    "sigma_n_wall": ("Pa", "normal stress of the grains on the top wall"),
    "q_over_p": ("1", "stress deviator over mean pressure q/p of the contact stress"),
    "gamma_dot": ("s-1", "shear rate from the grain velocity profile"),
    "profile_r2": ("1", "R2 of the linear fit of the grain velocity profile"),
    "I": ("1", "inertial number"),
    "a_c": ("1", "fabric anisotropy"),
    "a_n": ("1", "normal force anisotropy"),
    "a_t": ("1", "tangential force anisotropy"),
    "theta_c": ("rad", "fabric principal direction"),
    "theta_n": ("rad", "normal force principal direction"),
    "theta_t": ("rad", "tangential force principal direction"),
    "mu_b5": ("1", "(a_c + a_n + a_t)/2, the right-hand side of eq. B5"),
    "Z": ("1", "coordination number"),
    "Z_no_rattlers": ("1", "coordination number without rattlers"),
    "rattler_fraction": ("1", "fraction of rattlers among the grains of the control volume"),
    "gap": ("m", "distance between the wall surfaces"),
    "cv_height": ("m", "height of the control volume"),
}


def _case_attrs(cfg: Config, gamma_imposed: float) -> dict:
    return dict(case=cfg.case, group="dry", eta_f=0.0, gamma_dot_imposed=gamma_imposed,
                sigma_s=cfg.sigma_s, density_ratio=math.inf, rho_f=0.0, rho_s=cfg.rho_s,
                d_mean=cfg.d_mean, scene="dry_shear")


def steady_dataset(ts: dict[str, np.ndarray], cfg: Config, gamma_imposed: float,
                   costs: dict) -> tuple[xr.Dataset, dict]:
    """Steady-state statistics of a time series (window by diagnostics.steady.steady_start)."""
    i0 = steady.steady_start([ts["mu"], ts["phi"]])
    is_steady = i0 is not None
    i0 = len(ts["mu"]) // 2 if i0 is None else i0
    out = {}
    for name, (units, long_name) in QUANTITIES.items():
        m, sd, se = steady.summarize(ts[name][i0:])
        out[name] = (m, sd, se, units, long_name)
    # I from the window means (a per-sample |gamma_dot| would be biased by noise at low I)
    gd, sn = out["gamma_dot"], out["sigma_n"]
    i_mean = gd[0] * cfg.d_mean * math.sqrt(cfg.rho_s / sn[0])
    rel = math.hypot(gd[2] / gd[0], 0.5 * sn[2] / sn[0])
    out["I"] = (i_mean, out["I"][1], abs(i_mean) * rel, *QUANTITIES["I"])
    ds = xr.Dataset(attrs=_case_attrs(cfg, gamma_imposed))
    for name, (m, sd, se, units, long_name) in out.items():
        io.add_statistics(ds, name, m, sd, se, units, long_name)
    b5 = out["mu_b5"][0] / out["q_over_p"][0] - 1
    extra = {
        "steady": (1 if is_steady else 0, "1", "1 if a steady window was detected, else 0"),
        "steady_start_strain": (ts["strain"][i0], "1", "strain at which the steady window starts"),
        "homogeneous": (int(out["profile_r2"][0] > 0.9), "1",
                        "1 if the mean profile R2 exceeds 0.9, else 0"),
        "b5_relative_error": (b5, "1", "(a_c+a_n+a_t)/2 over q/p, minus 1 (eq. B5)"),
        **{k: (v, u, ln) for k, (v, u, ln) in costs.items()},
    }
    for name, (v, units, long_name) in extra.items():
        ds[name] = io.variable((), v, units, long_name)
    summary = {k: v[0] for k, v in out.items()} | {k: v[0] for k, v in extra.items()}
    summary |= {k + "_sem": v[2] for k, v in out.items()}
    return ds, summary


def run(cfg: Config, out_dir: str | Path, progress=print) -> dict:
    """Compact, shear to ``strain``, sample, and write the outputs; returns a summary dict."""
    out_dir = Path(out_dir)
    t_start = time.perf_counter()
    cell, s, compaction_steps = build(cfg)
    y_b, y_t = packing.wall_surfaces(s.particles, s.wall.y, rough_top=True)
    packing.control_volume(y_b, y_t, cfg.d_mean, s.length_x, cfg.excluded_layers)  # refuse early
    gap = y_t - y_b
    if cfg.wall_velocity is not None:
        u_wall = cfg.wall_velocity
    else:
        u_wall = cfg.inertial_number * gap * math.sqrt(cfg.sigma_s / cfg.rho_s) / cfg.d_mean
    s.wall.set_velocity_x(u_wall)
    gamma_imposed = u_wall / gap
    n_samples = max(int(round(cfg.strain / cfg.sample_strain)), 1)
    steps_per_sample = max(int(round(cfg.sample_strain / (gamma_imposed * s.dt_si))), 1)
    progress(f"dry_shear {cfg.case}: {s.particles.n} grains, dt = {s.dt_si:.3e} s, "
             f"U = {u_wall:.4e} m/s, {n_samples} samples x {steps_per_sample} steps")
    rows = []
    t0 = time.perf_counter()
    steps0 = s.steps
    for k in range(n_samples):
        s = advance(s, steps_per_sample)
        row = sample(s, cfg.d_mean, cfg.rho_s, cfg.excluded_layers)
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
    t_ds = xr.Dataset(coords={"time": io.variable(("time",), ts["time"], "s", "simulated time")},
                      attrs=_case_attrs(cfg, gamma_imposed))
    t_ds["strain"] = io.variable(("time",), ts["strain"], "1", "shear strain U t / H")
    for name, (units, long_name) in QUANTITIES.items():
        t_ds[name] = io.variable(("time",), ts[name], units, long_name)
    h = io.case_hash(asdict(cfg))
    io.write_netcdf(t_ds, out_dir / "timeseries.nc", h)
    io.write_netcdf(steady_ds, out_dir / "steady.nc", h)
    record = dict(config=asdict(cfg), case_hash=h, dt_si=s.dt_si, wall_velocity=u_wall,
                  gap=gap, compaction_steps=compaction_steps, shear_steps=shear_steps,
                  wall_time=wall_time, summary=summary)
    io.write_json(record, out_dir / "run.json")
    progress(f"  done in {wall_time:.1f} s: mu = {summary['mu']:.4f} +- {summary['mu_sem']:.4f},"
             f" phi = {summary['phi']:.4f} +- {summary['phi_sem']:.4f}, I = {summary['I']:.3e}")
    return record
