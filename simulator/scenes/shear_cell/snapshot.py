"""A picture's worth of a shear cell: the grains, their contact forces and the fluid fields of one
instant, as a netCDF file (``snapshot.nc`` at the end of a run; with ``run.snapshot_strain``,
``snapshots/strain_<k>.nc`` along the run), from which :mod:`simulator.analysis.pictures` draws
the case as the paper's Fig. 1 does and ``python -m simulator movie`` animates it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from simulator import io
from simulator.coupling import step as coupled
from simulator.dem import contacts as ct
from simulator.lbm import fields


def snapshot(c: coupled.Coupling, s: coupled.CoupledState, strain: float, attrs: dict) -> xr.Dataset:
    """The instant as a dataset: per grain (``grain``) centre, radius, velocity and kind; per
    contact (``contact``) the two grains and the normal force; on the lattice (``y``, ``x``) the
    fluid velocity and pressure (NaN on solid nodes), in SI."""
    p = s.dem.particles
    contacts = ct.contact_list(p, s.dem.neighbours, s.dem.law, s.dem.length_x)
    fi = fields.streamed(s.fluid.f, s.fluid.nx)
    ux, uy = fields.velocity(fi)
    solid = ~s.grains.mapping.fluid_mask()
    u = c.units
    ny, nx = solid.shape

    def on_fluid(a):
        return np.where(solid, np.nan, a)

    ds = xr.Dataset(coords={
        "grain": io.variable(("grain",), np.arange(p.n), "1", "grain index"),
        "contact": io.variable(("contact",), np.arange(contacts.n), "1", "contact index"),
        "y": io.variable(("y",), (np.arange(ny) + 0.5) * u.dx_si, "m", "node height"),
        "x": io.variable(("x",), (np.arange(nx) + 0.5) * u.dx_si, "m", "node abscissa"),
    }, attrs={**attrs, "strain": float(strain), "length_x": float(s.dem.length_x),
              "wall_y": float(s.dem.wall.y)})
    grain = {"grain_x": (p.pos[:, 0], "m", "grain centre, x"),
             "grain_y": (p.pos[:, 1], "m", "grain centre, y"),
             "grain_radius": (p.radius, "m", "grain contact radius"),
             "grain_vx": (p.vel[:, 0], "m s-1", "grain velocity, x"),
             "grain_vy": (p.vel[:, 1], "m s-1", "grain velocity, y"),
             "grain_kind": (p.kind.astype(np.int64), "1", "0 free, 1 glued to the bottom wall, "
                            "2 glued to the top wall")}
    for name, (v, units, long_name) in grain.items():
        ds[name] = io.variable(("grain",), v, units, long_name)
    ds["contact_i"] = io.variable(("contact",), contacts.i.astype(np.int64), "1", "first grain")
    ds["contact_j"] = io.variable(("contact",), contacts.j.astype(np.int64), "1", "second grain")
    ds["contact_fn"] = io.variable(("contact",), contacts.fn, "N m-1",
                                   "normal contact force (per unit depth)")
    ds["fluid_ux"] = io.variable(("y", "x"), on_fluid(u.velocity_si(ux)), "m s-1",
                                 "fluid velocity, x (NaN on solid nodes)")
    ds["fluid_uy"] = io.variable(("y", "x"), on_fluid(u.velocity_si(uy)), "m s-1",
                                 "fluid velocity, y (NaN on solid nodes)")
    ds["fluid_pressure"] = io.variable(("y", "x"), on_fluid(u.stress_si(fields.pressure(fi))), "Pa",
                                       "fluid pressure (lattice c_s^2 rho, NaN on solid nodes)")
    return ds


def write_snapshot(c: coupled.Coupling, s: coupled.CoupledState, strain: float, attrs: dict,
                   path: str | Path) -> Path:
    return io.write_netcdf(snapshot(c, s, strain, attrs), path)
