"""A box of fluid, of grains, or of both: the one scene format for small studies and tests.

Scene file (YAML, ``scene: box``; the keys, their defaults and refusals are
:mod:`simulator.scenes.box_config`'s ``Config``, grains one by one as its ``Grain``)::

    scene: box
    nx: 64            # lattice nodes along x (periodic) ...
    ny: 96            # ... and y
    dx: 1.25e-4       # lattice spacing [m]
    y: walls          # or periodic
    fluid: true       # false: grains only (DEM, no lattice allocated)
    nu: 1.0e-5        # kinematic viscosity [m2 s-1]
    tau: 0.8          # give tau (lattice units) ...
    # u_max: 0.01     # ... or the fastest fluid speed [m s-1] (dt from the Mach bound)
    gravity: [0, -0.1]
    grains:
      - {x: 2.5e-3, y: 9.0e-3, radius: 5.0e-4, density: 2000.0}
      - {x: 1.0e-3, y: 2.0e-3, radius: 5.0e-4, density: 2000.0, motion: fixed}
    duration: 1.0     # [s]
    sample_every: 0.01

Only the parts a scene needs are built (DESIGN.md sec. 3): no grains -> the fluid step alone; no
fluid -> the DEM alone; grains all fixed -> the fluid past them, no DEM
(:mod:`simulator.coupling.fixed`); otherwise :mod:`simulator.coupling.step`. ``boundary``
chooses the grains' boundary in the fluid (halfway bounce-back or interpolated,
:mod:`simulator.coupling.exchange`). Outputs: DIR/timeseries.nc (per sample and grain:
hydrodynamic force and torque, velocity, angular velocity, position; per sample the fluid's mean
and superficial velocity and, for a periodic box driven by a body force along x, the
permeability k = nu U / g_x), DIR/snapshots.nc when ``snapshot_every`` is set (fluid velocity and
density), DIR/run.json.

Refused before any step, with the fix named: grains overlapping a wall or each other, a gap that
leaves no fluid node between touching grains, tau or Mach outside the window (the fluid bound
against u_max and the scene's own wall and grain speeds, the solid bound of
:data:`simulator.units.SOLID_MACH_MAX` against the grains'), prescribed grains but none free (the
DEM needs one), fixed grains without fluid (nothing would move). The DEM has no contact with the lattice walls: a grain that reaches one
stops the run with an error (keep grains away from walls, or use periodic y).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path

import numpy as np
import xarray as xr

from simulator import io, units
from simulator.coupling import fixed
from simulator.coupling import step as coupled
from simulator.coupling.band import solid_lists
from simulator.coupling.boundary import is_interpolated
from simulator.coupling.mapping import hydrodynamic_radius
from simulator.dem import contacts as ct
from simulator.dem import integrate
from simulator.dem.particles import BOTTOM, FREE, make_particles
from simulator.lbm import fields, solver
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.config import from_mapping
from simulator.scenes import cost
from simulator.scenes.box_config import Config
from simulator.scenes.interface import Scene, to_stderr

# --------------------------------------------------------------------------- building
def speeds(cfg: Config) -> tuple[float, float]:
    """(fastest fluid speed, fastest solid speed) [m s-1] the Mach bounds are checked against:
    ``u_max`` and the walls for the fluid; the grains' initial or imposed velocity plus rim
    speed for the solids (which also move the fluid next to them)."""
    solid = max([math.hypot(g.vx, g.vy) + abs(g.omega) * g.radius for g in cfg.grains] + [0.0])
    fluid = max(0.0 if cfg.u_max is None else cfg.u_max, abs(cfg.wall_velocity_bottom),
                abs(cfg.wall_velocity_top), solid)
    return fluid, solid


def lattice(cfg: Config) -> units.FluidLattice:
    """The fluid's lattice, refused outside the stability window (StabilityError names the fix):
    tau, the fluid Mach bound and the solid Mach bound of :mod:`simulator.units`."""
    u_fluid, u_solid = speeds(cfg)
    if cfg.tau is None:
        return units.fluid_lattice(d_si=cfg.dx, d_over_dx=1.0, nu_si=cfg.nu, rho_si=cfg.rho_f,
                                   u_max_si=u_fluid, u_solid_max_si=u_solid)
    lat = units.fluid_lattice_from_tau(d_si=cfg.dx, d_over_dx=1.0, nu_si=cfg.nu,
                                       rho_si=cfg.rho_f, tau=cfg.tau, u_max_si=u_fluid)
    mach_solid = lat.units.velocity_lu(u_solid) / units.CS_LU
    if mach_solid > lat.window.solid_mach_max:
        # at fixed tau, dt ~ dx^2 and the lattice speed ~ dx: refine by the Mach ratio
        factor = mach_solid / lat.window.solid_mach_max
        raise units.StabilityError(
            f"a grain moves at solid Mach {mach_solid:.4g} > {lat.window.solid_mach_max} at tau "
            f"= {cfg.tau:g} (each covered node is an acoustic pulse ~ that Mach number). "
            f"Smallest fix: dx <= {cfg.dx / factor:.4g} m, or tau <= "
            f"{0.5 + (cfg.tau - 0.5) / factor:.6g}, or slower grains.")
    return lat


def particles(cfg: Config):
    """DEM particles (SI) of the listed grains; fixed and prescribed ones are glued (kind
    BOTTOM: inv_mass = 0, so they keep their velocity) and move at it."""
    gs = cfg.grains
    pos = np.array([[g.x, g.y] for g in gs], dtype=float).reshape(-1, 2)
    radius = np.array([g.radius for g in gs], dtype=float)
    kind = np.array([FREE if g.motion == "free" else BOTTOM for g in gs], dtype=np.int8)
    p = make_particles(pos, radius, 1.0, kind=kind, vel=np.array([[g.vx, g.vy] for g in gs]))
    # per-grain densities: make_particles takes one; rescale mass, inertia and their inverses
    rho = np.array([g.density for g in gs], dtype=float)
    p = dataclasses.replace(p, mass=p.mass * rho, inertia=p.inertia * rho,
                            inv_mass=p.inv_mass / rho, inv_inertia=p.inv_inertia / rho)
    p.omega[:] = [g.omega for g in gs]
    return p


def law(cfg: Config):
    return ct.law_table(ct.PairLaw(cfg.kn, cfg.restitution, cfg.mu))


@dataclass(frozen=True)
class Built:
    """What :func:`build` composed: a stepper over one of three states, and its numbers."""

    kind: str  # "fluid", "grains", "fixed" or "coupled"
    model: object
    state: object
    dt_si: float
    lattice: units.FluidLattice | None


def build(cfg: Config) -> Built:
    """Compose only the parts the scene needs; raises StabilityError/ValueError before a step."""
    lat = lattice(cfg) if cfg.fluid else None
    if cfg.fluid:
        u = lat.units
        g = np.asarray(cfg.body_force, float)
        boundaries = make_boundaries(cfg.y, u.velocity_lu(cfg.wall_velocity_bottom),
                                     u.velocity_lu(cfg.wall_velocity_top)) if cfg.y == "walls" \
            else make_boundaries(cfg.y)
        fluid = solver.Fluid(Relaxation.mrt(lat.tau), boundaries,
                             force_lu=tuple(u.force_density_lu(cfg.rho_f * g)))
        state = solver.FluidState.uniform(cfg.ny, cfg.nx)
        if not cfg.grains:
            return Built("fluid", fluid, state, u.dt_si, lat)
        hydrodynamic_radius(np.array([gr.radius for gr in cfg.grains]) / u.dx_si, cfg.gap_lu)
        if cfg.fixed_bed:
            bed = fixed.FixedBed.build(
                fluid, cfg.ny, cfg.nx, [[gr.x / u.dx_si, gr.y / u.dx_si] for gr in cfg.grains],
                [gr.radius / u.dx_si for gr in cfg.grains], gap_lu=cfg.gap_lu,
                interpolated=is_interpolated(cfg.boundary))
            return Built("fixed", bed, state, u.dt_si, lat)
        p = particles(cfg)
        weight = (p.mass - cfg.rho_f * np.pi * p.radius**2)[:, None] * np.asarray(cfg.gravity)
        c, s = coupled.build(fluid, state, u, p, law(cfg), gap_lu=cfg.gap_lu,
                             virtual_mass=cfg.virtual_mass, average=cfg.average,
                             grain_force_si=weight, boundary=cfg.boundary)
        return Built("coupled", c, s, u.dt_si, lat)
    p = particles(cfg)
    p.ext_force[:] = p.mass[:, None] * np.asarray(cfg.gravity)
    dem = integrate.make_system(p, law(cfg), cfg.nx * cfg.dx)
    return Built("grains", None, dem, dem.dt_si, None)


# --------------------------------------------------------------------------- running
def steps_per_sample(cfg: Config, dt_si: float) -> tuple[int, int]:
    """(lattice or DEM steps per sample, number of samples)."""
    per = max(1, int(round(cfg.sample_every / dt_si)))
    return per, max(1, int(math.ceil(cfg.duration / (per * dt_si))))


def hydrodynamic_si(c: coupled.Coupling, s: coupled.CoupledState):
    """(force (N, 2) [N m-1], torque (N,) [N]) the grains are given for the coming sub-cycle."""
    held = 0.5 * (s.force_lu + s.previous_lu) if c.average else s.force_lu
    return c.units.force_si(held[:, :2]), coupled.torque_si(c.units, held[:, 2])


def _mapping(b: Built):
    """The grains' lattice view of a scene with grains in the fluid (None without)."""
    if b.kind == "coupled":
        return b.state.grains.mapping
    if b.kind == "fixed":
        return b.model.grains.mapping
    return None


def fluid_fields(b: Built):
    """(ux, uy [m s-1], rho [kg m-3]) on the lattice (y, x); NaN velocity on solid nodes."""
    fluid = b.model if b.kind == "fluid" else b.model.fluid
    state = b.state.fluid if b.kind == "coupled" else b.state
    fi = state.interior()
    force = fluid.force_lu
    # stored post-collision: j* = j + F, so the Guo velocity (j + F/2)/rho is (j* - F/2)/rho
    ux, uy = fields.velocity(fi, force=(-force[0], -force[1]))
    rho = fields.density(fi)
    mapping = _mapping(b)
    if mapping is not None:
        solid = ~mapping.fluid_mask()
        ux, uy = np.where(solid, np.nan, ux), np.where(solid, np.nan, uy)
    u = b.lattice.units
    return u.velocity_si(ux), u.velocity_si(uy), u.density_si(rho)


def _fixed_rows(cfg: Config, b: Built):
    """The rows of :func:`_grain_rows` for grains at rest: the force of the last two steps
    (``average``) or the last one, SI."""
    f_lu, t_lu = fixed.held_forces(b.model, cfg.average)
    u = b.lattice.units
    f, t = u.force_si(f_lu), coupled.torque_si(u, t_lu)
    zero = np.zeros(len(cfg.grains))
    return dict(force_x=f[:, 0], force_y=f[:, 1], torque=t, contact_force_x=zero,
                contact_force_y=zero, vx=zero, vy=zero, omega=zero,
                x=np.array([g.x for g in cfg.grains]), y=np.array([g.y for g in cfg.grains]))


def _grain_rows(b: Built):
    p = b.state.dem.particles if b.kind == "coupled" else b.state.particles
    if b.kind == "coupled":
        f, t = hydrodynamic_si(b.model, b.state)
    else:
        f, t = np.zeros((p.n, 2)), np.zeros(p.n)
    return dict(force_x=f[:, 0], force_y=f[:, 1], torque=t, contact_force_x=p.force[:, 0].copy(),
                contact_force_y=p.force[:, 1].copy(), vx=p.vel[:, 0].copy(),
                vy=p.vel[:, 1].copy(), omega=p.omega.copy(), x=p.pos[:, 0].copy(),
                y=p.pos[:, 1].copy())


GRAIN_VARIABLES = {
    "force_x": ("N m-1", "hydrodynamic force on the grain, x (per unit depth; held over the "
                "next lattice step)"),
    "force_y": ("N m-1", "hydrodynamic force on the grain, y (per unit depth)"),
    "torque": ("N", "hydrodynamic torque on the grain (per unit depth)"),
    "contact_force_x": ("N m-1", "contact force on the grain, x (per unit depth)"),
    "contact_force_y": ("N m-1", "contact force on the grain, y (per unit depth)"),
    "vx": ("m s-1", "grain velocity, x"),
    "vy": ("m s-1", "grain velocity, y"),
    "omega": ("s-1", "grain angular velocity"),
    "x": ("m", "grain centre, x"),
    "y": ("m", "grain centre, y"),
}


def measures_permeability(cfg: Config) -> bool:
    """A fixed bed in a periodic box driven along x alone: Darcy's k = nu U / g_x is then what
    the superficial velocity measures (walls or moving grains would add their own drag)."""
    return (cfg.fixed_bed and cfg.fluid and cfg.y == "periodic" and cfg.body_force[0] != 0
            and cfg.body_force[1] == 0)


def _check_walls(cfg: Config, b: Built, step: int) -> None:
    if cfg.y != "walls" or b.kind != "coupled":
        return
    p = b.state.dem.particles
    r_h = b.state.grains.mapping.r_h * cfg.dx
    bad = np.flatnonzero((p.pos[:, 1] - r_h < 0) | (p.pos[:, 1] + r_h > cfg.ny * cfg.dx))
    if bad.size:
        raise RuntimeError(f"grain {bad[0]} reached a lattice wall at step {step} (y = "
                           f"{p.pos[bad[0], 1]:.4g} m): the DEM has no contact with the lattice "
                           "walls; keep grains away from them or use y: periodic")


def _advance(b: Built, n: int) -> Built:
    if b.kind == "fixed":
        return dataclasses.replace(b, state=fixed.advance(b.model, b.state, n))
    if b.kind == "coupled":
        return dataclasses.replace(b, state=coupled.advance(b.model, b.state, n))
    if b.kind == "fluid":
        return dataclasses.replace(b, state=solver.advance(b.model, b.state, n))
    return dataclasses.replace(b, state=integrate.advance(b.state, n))


def run(cfg: Config, out_dir: str | Path, progress=to_stderr) -> dict:
    """Build, run ``duration`` with a sample every ``sample_every``, write the outputs."""
    out_dir = Path(out_dir)
    t_start = time.perf_counter()
    b = build(cfg)
    per, n_samples = steps_per_sample(cfg, b.dt_si)
    snap_every = None if cfg.snapshot_every is None or not cfg.fluid else \
        max(1, int(round(cfg.snapshot_every / (per * b.dt_si))))
    progress(f"box {cfg.case}: {b.kind}, dt = {b.dt_si:.4g} s, {n_samples} samples x {per} steps")
    times, rows, fluid_rows, snaps, snap_times = [], [], [], [], []
    for k in range(n_samples):
        b = _advance(b, per)
        _check_walls(cfg, b, (k + 1) * per)
        times.append((k + 1) * per * b.dt_si)
        if cfg.grains:
            rows.append(_fixed_rows(cfg, b) if b.kind == "fixed" else _grain_rows(b))
        if cfg.fluid:
            ux, uy, rho = fluid_fields(b)
            fluid_rows.append((np.nanmean(ux), np.nanmean(uy), np.nanmax(np.hypot(ux, uy)),
                               np.nansum(ux) / ux.size))
            if snap_every and (k + 1) % snap_every == 0:
                snaps.append((ux, uy, rho))
                snap_times.append(times[-1])
        if (k + 1) % max(n_samples // 10, 1) == 0:
            el = time.perf_counter() - t_start
            progress(f"  t = {times[-1]:.4g} s ({k + 1}/{n_samples}), ETA "
                     f"{el / (k + 1) * (n_samples - k - 1):.0f} s")
    wall = time.perf_counter() - t_start
    h = io.case_hash(asdict(cfg))
    ds = xr.Dataset(coords={"time": io.time_variable(times)},
                    attrs=dict(case=cfg.case, scene="box", composition=b.kind))
    if cfg.grains:
        ds = ds.assign_coords(grain=io.variable(("grain",), np.arange(len(cfg.grains)), "1",
                                                "grain index (order of the scene file)"))
        for name, (unit, long_name) in GRAIN_VARIABLES.items():
            ds[name] = io.variable(("time", "grain"), np.array([r[name] for r in rows]), unit,
                                   long_name)
    if cfg.fluid:
        f = np.array(fluid_rows)
        ds["fluid_ux_mean"] = io.variable(("time",), f[:, 0], "m s-1", "mean fluid velocity, x")
        ds["fluid_uy_mean"] = io.variable(("time",), f[:, 1], "m s-1", "mean fluid velocity, y")
        ds["fluid_speed_max"] = io.variable(("time",), f[:, 2], "m s-1", "largest fluid speed")
        ds["fluid_ux_superficial"] = io.variable(
            ("time",), f[:, 3], "m s-1", "superficial fluid velocity, x (fluid flux over the "
            "whole box area, solid nodes counted as zero)")
        if measures_permeability(cfg):
            ds["permeability"] = io.variable(
                ("time",), cfg.nu * f[:, 3] / cfg.body_force[0], "m2",
                "permeability k = nu U / g_x of the fixed grains (Darcy; U the superficial "
                "velocity)")
    io.write_netcdf(ds, out_dir / "timeseries.nc", h)
    if snaps:
        y = (np.arange(cfg.ny) + 0.5) * cfg.dx
        x = (np.arange(cfg.nx) + 0.5) * cfg.dx
        sd = xr.Dataset(coords={
            "time": io.time_variable(snap_times),
            "y": io.variable(("y",), y, "m", "node height"),
            "x": io.variable(("x",), x, "m", "node abscissa")})
        for k, (name, unit, long_name) in enumerate((
                ("ux", "m s-1", "fluid velocity, x (NaN on solid nodes)"),
                ("uy", "m s-1", "fluid velocity, y (NaN on solid nodes)"),
                ("rho", "kg m-3", "fluid density"))):
            sd[name] = io.variable(("time", "y", "x"), np.array([s[k] for s in snaps]), unit,
                                   long_name)
        io.write_netcdf(sd, out_dir / "snapshots.nc", h)
    steps = n_samples * per
    nodes = cfg.nx * cfg.ny if cfg.fluid else 0
    record = dict(config=asdict(cfg), case_hash=h, composition=b.kind, dt_si=b.dt_si,
                  steps=steps, wall_time=wall, mlups=nodes * steps / wall / 1e6,
                  margins=b.lattice.margins if b.lattice else None,
                  n_sub=b.model.n_sub if b.kind == "coupled" else None)
    io.write_json(record, out_dir / "run.json")
    progress(f"  done in {wall:.1f} s ({record['mlups']:.2f} MLUPS)")
    return record


# --------------------------------------------------------------------------- check
def check(cfg: Config) -> str:
    """What ``run`` would do, without running: lattice mapping, margins, cost; raises the
    refusal (StabilityError, ValueError) if the scene is outside the window."""
    b = build(cfg)
    per, n_samples = steps_per_sample(cfg, b.dt_si)
    steps = per * n_samples
    lines = [f"box {cfg.case}: {b.kind} ({len(cfg.grains)} grains), box {cfg.nx * cfg.dx:.4g} x "
             f"{cfg.ny * cfg.dx:.4g} m, x periodic, y {cfg.y}"]
    cost_s = 0.0
    if b.lattice is not None:
        lat = b.lattice
        lines.append(f"lattice: {cfg.nx} x {cfg.ny} nodes, dx = {cfg.dx:.4g} m, dt = "
                     f"{lat.units.dt_si:.4g} s, tau = {lat.tau:.4f}, Mach(u_max) = {lat.mach:.4f}")
        lines.append("margins: " + ", ".join(f"{k} = {v:.4g}" for k, v in lat.margins.items()))
        # a fixed bed's step is the coupled one without DEM and move: the coupled rate bounds it
        grains_d = [2 * g.radius / cfg.dx for g in cfg.grains]
        cost_s += cost.lattice_seconds(cfg.nx * cfg.ny, steps,
                                       coupled=b.kind in ("coupled", "fixed"),
                                       d_over_dx=float(np.mean(grains_d)) if grains_d else 8.0,
                                       interpolated=is_interpolated(cfg.boundary))
    if b.kind in ("coupled", "fixed"):
        m = _mapping(b)
        solid_start = solid_lists(m)[0]
        lines.append(f"grains on the lattice: {cfg.boundary}, gap {m.gap_lu:g} node(s), solid nodes "
                     f"{solid_start[-1]}, boundary links {m.link_start[-1]}, conflicts "
                     f"{m.conflicts}")
        for g in range(min(m.n_grains, 10)):
            lines.append(f"  grain {g}: r = {cfg.grains[g].radius / cfg.dx:.3g} lu, r_h = "
                         f"{m.r_h[g]:.3g} lu, {solid_start[g + 1] - solid_start[g]} solid "
                         f"nodes, {m.link_start[g + 1] - m.link_start[g]} links, "
                         f"{cfg.grains[g].motion}")
    if b.kind == "fixed":
        lines.append("DEM: none (every grain fixed)" + (
            "; permeability k = nu U / g_x written" if measures_permeability(cfg) else ""))
    elif b.kind == "coupled":
        t_c = integrate.contact_time(b.state.dem.particles, b.state.dem.law)
        lines.append(f"DEM: {b.model.n_sub} sub-steps of {b.state.dem.dt_si:.4g} s per lattice "
                     f"step (t_c = {t_c:.4g} s)")
    elif b.kind == "grains":
        lines.append(f"DEM: dt = {b.dt_si:.4g} s (t_c = "
                     f"{integrate.contact_time(b.state.particles, b.state.law):.4g} s)")
        cost_s += cost.dem_seconds(len(cfg.grains), steps)
    lines.append(f"run: {steps} steps ({n_samples} samples x {per}), {steps * b.dt_si:.4g} s "
                 f"simulated; estimated cost ~{cost_s:.3g} s on one core ({cost.rates_text()})")
    return "\n".join(lines)


SCENE = Scene(name="box", load=partial(from_mapping, Config), check=check, run=run,
              resumable=False, outputs=("timeseries.nc", "snapshots.nc", "run.json"))
