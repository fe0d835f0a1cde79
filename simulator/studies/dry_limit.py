"""The dry limit of the campaign's DEM (``snakemake --cores 2 dry``): plane shear without fluid.

The same grains and contact law as the campaign's shear cells (its ``material`` block: friction,
restitution, stiffness, tangential spring and damping), sheared dry between rough walls at five
imposed inertial numbers I ~ 1e-3 .. 1e-1 (:mod:`simulator.scenes.dry_shear`, 400 grains). In
the dry limit St → ∞ and Im = I (eq. 1), so these cases are where eqs. (2), (3) must meet the
granular rheology of the DEM alone: the report draws them beside the immersed cases, with the
paper's laws at Im = I.

One job per target I writes ``<out>/steady.nc`` and a row (JSON); :func:`write_table` gathers the
rows along ``dry_case`` into ``table.nc`` and ``table.csv``.
"""
from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np
import xarray as xr

from simulator import io
from simulator.dem.contacts import damping_ratio
from simulator.scenes import dry_shear
from simulator.scenes.shear_cell.settings import Material
from simulator.threads import RULE_THREADS, use_threads

TARGET_I = (1e-3, 3e-3, 1e-2, 3e-2, 1e-1)
#: Shear strain per case. The start-up (wall set to U on a packing at rest) is momentum diffusion
#: across the gap H with ν = μ σn / (ρs γ̇), which lasts ~ (H/d)² I² / μ strains: ~0.1 at
#: I ≤ 1e-2, ~1 at 3e-2, ~13 at 1e-1 (H ~ 20 d); at 1e-1 a strain of 3 left I still rising and
#: the wall shear stress 50 % above the bulk's, with 30 the two agree within 2 %.
STRAIN = {1e-3: 3.0, 3e-3: 3.0, 1e-2: 3.0, 3e-2: 10.0, 1e-1: 30.0}
N_GRAINS = 400

#: the row of each case: name -> (units, long_name); text has no unit
COLUMNS = {
    "target_I": ("1", "imposed inertial number of the wall speed"),
    "I": ("1", "inertial number from the measured shear rate and normal stress"),
    "I_sem": ("1", "standard error of I"),
    "mu": ("1", "bulk friction sigma_t / sigma_n"),
    "mu_sem": ("1", "standard error of mu"),
    "phi": ("1", "packing fraction"),
    "phi_sem": ("1", "standard error of phi"),
    "steady": ("1", "1 if mu and Phi reached a steady window"),
    "wall_time": ("s", "run wall-clock time"),
}


def case_name(target: float) -> str:
    return f"I{target:g}"


def config(target: float, material: dict | None = None, cell: dict | None = None
           ) -> dry_shear.Config:
    """The dry cell at one target I with the campaign's contact law (``material``: the workflow
    config's block, its omitted keys at the shear cell's defaults; the tangential damping left
    null there is the normal damping ratio of the restitution, as in the shear cell). ``cell``:
    the config's ``dry`` block (``n_grains``, ``length_x_d``, ``strain_factor``)."""
    if target not in STRAIN:
        raise ValueError(f"dry target I {target!r} is not one of {TARGET_I}")
    cell = {"n_grains": N_GRAINS, "length_x_d": 20.0, "strain_factor": 1.0, **(cell or {})}
    m = Material(**(material or {}))
    zeta_t = damping_ratio(m.restitution) if m.zeta_t is None else m.zeta_t
    return dry_shear.Config(n_grains=int(cell["n_grains"]), length_x_d=float(cell["length_x_d"]),
                            inertial_number=target,
                            strain=STRAIN[target] * float(cell["strain_factor"]),
                            mu_s=m.mu_s, mu_wall=m.mu_s, restitution=m.restitution,
                            stiffness_ratio=m.stiffness_ratio, kt_ratio=m.kt_ratio,
                            zeta_t=zeta_t, case=case_name(target))


def row(target: float, record: dict) -> dict:
    """A table row from a dry run's record (:func:`simulator.scenes.dry_shear.run`)."""
    s = record["summary"]
    return {"target_I": target, **{k: float(s[k]) for k in COLUMNS if k in s},
            "steady": float(s["steady"]), "wall_time": float(record["wall_time"])}


def run_job(target: float, material: dict | None, cell: dict | None, out_dir: str,
            row_path: str, log_path: str, threads: int = 1) -> dict:
    """One workflow job: the dry cell at ``target``, its progress to the log, its row as JSON."""
    use_threads(threads, name=RULE_THREADS)
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w") as log, contextlib.redirect_stderr(log):
        cfg = config(target, material, cell)
        record = dry_shear.run(cfg, out_dir, progress=lambda text: print(text, file=log,
                                                                          flush=True))
    out = row(target, record)
    io.write_json(out, row_path)
    return out


def table(rows: list[dict]) -> xr.Dataset:
    """The dry sweep along ``dry_case`` (units and long names in attributes), by target I."""
    rows = sorted(rows, key=lambda r: r["target_I"])
    ds = xr.Dataset(coords={"dry_case": xr.Variable(
        ("dry_case",), np.array([case_name(r["target_I"]) for r in rows], dtype=object),
        attrs={"long_name": "dry plane-shear case (its target inertial number)"})},
        attrs={"title": "dry limit of the campaign's DEM: plane shear without fluid"})
    for name, (units, long_name) in COLUMNS.items():
        ds[name] = io.variable(("dry_case",), np.array([r[name] for r in rows], dtype=float),
                               units, long_name)
    return ds


def write_table(rows: list[dict], csv_path: str | Path, nc_path: str | Path) -> xr.Dataset:
    ds = table(rows)
    io.write_text(ds.to_dataframe().to_csv(float_format="%.5g"), csv_path)
    io.write_netcdf(ds, nc_path)
    return ds
