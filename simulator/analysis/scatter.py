"""The run-to-run scatter of a case: the same case run from other packings (``setup.seed``).

The block sem of a case's time series says how well its time average is known, not how far
another packing of the same case would land: packings scatter by several block sems. The
campaign therefore runs a few of its cases again with other seeds (the workflow's
``replicates``), and the fits add this scatter to every case's sem in quadrature, measured for
the numerics in use rather than taken from an earlier study.

For each replicated case, the sample std over its packings (only runs that are steady and
homogeneous, as the fits use) of mu and Phi, and relative to their mean of the measured shear
rate and normal stress (they set I, Iv and Im); pooled over the cases,
s^2 = sum_i (n_i - 1) s_i^2 / sum_i (n_i - 1), with sum_i (n_i - 1) degrees of freedom.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from simulator.io import stamp, write_netcdf

#: name -> (long name, relative): the quantities whose scatter the fits use; a relative one is
#: the std over the mean
QUANTITIES = {"mu": ("bulk friction coefficient", False), "phi": ("packing fraction", False),
              "gamma_dot": ("measured shear rate", True), "sigma_n": ("granular normal stress", True)}


@dataclass(frozen=True)
class Floor:
    """The run-to-run scatter the fits add to each case's sem in quadrature (NaN: none
    measured): absolute for mu and phi, relative for gamma_dot and sigma_n."""

    mu: float
    phi: float
    gamma_dot_rel: float
    sigma_n_rel: float
    source: str

    @classmethod
    def from_attrs(cls, attrs: dict) -> "Floor":
        """The floor a fits.nc was fitted with (its ``run_to_run_*`` attributes)."""
        if "run_to_run_mu" not in attrs:
            return cls.none("the fits record none")
        return cls(*(float(attrs[f"run_to_run_{k}"]) for k in ("mu", "phi", "gamma_dot_rel",
                                                               "sigma_n_rel")),
                   str(attrs.get("run_to_run_source", "")))

    @classmethod
    def none(cls, why: str) -> "Floor":
        nan = float("nan")
        return cls(nan, nan, nan, nan, f"none: {why}; the errors are block sems alone")


def _usable(path: Path) -> dict | None:
    """mu and phi of a steady, homogeneous run (its status.json's steady.nc), else None."""
    record = json.loads(path.read_text())
    if record.get("status") != "ok":
        return None
    with xr.open_dataset(path.with_name("steady.nc")) as ds:
        if int(ds["steady"]) != 1 or int(ds["homogeneous"]) != 1:
            return None
        return {q: float(ds[q]) for q in QUANTITIES}


def run_to_run_scatter(groups: dict[str, list[str | os.PathLike]]) -> xr.Dataset:
    """The scatter dataset from ``groups``: case -> the ``status.json`` of each of its packings
    (the campaign's own run among them). Dimension ``replicated_case``: the packings used,
    the per-case std of each quantity; 0-d: the pooled std and its degrees of freedom."""
    cases = sorted(groups)
    used, stds = [], {q: [] for q in QUANTITIES}
    pooled = {q: [0.0, 0] for q in QUANTITIES}
    for case in cases:
        values = [v for v in (_usable(Path(p)) for p in groups[case]) if v is not None]
        used.append(len(values))
        for q, (_, relative) in QUANTITIES.items():
            x = np.array([v[q] for v in values])
            s = float(np.std(x, ddof=1)) if x.size >= 2 else np.nan
            s = s / abs(float(np.mean(x))) if relative and x.size >= 2 else s
            stds[q].append(s)
            if x.size >= 2:
                pooled[q][0] += (x.size - 1) * s**2
                pooled[q][1] += x.size - 1
    ds = xr.Dataset(coords={"replicated_case": ("replicated_case", np.array(cases, dtype=object),
                                                {"long_name": "case run from several packings"})})
    ds["packings"] = ("replicated_case", np.array(used, dtype=float),
                      {"units": "1", "long_name": "packings of the case that ran steady and "
                       "homogeneous (the ones counted)"})
    for q, (long_name, relative) in QUANTITIES.items():
        what = f"{'relative ' if relative else ''}std of the {long_name}"
        ds[q + "_std_packings"] = ("replicated_case", np.array(stds[q]),
                                   {"units": "1", "long_name": f"{what} over the case's packings"})
        ss, dof = pooled[q]
        ds[q + "_scatter"] = ((), np.sqrt(ss / dof) if dof else np.nan,
                              {"units": "1", "long_name": f"run-to-run {what}, pooled over the "
                               "replicated cases"})
        ds[q + "_scatter_dof"] = ((), float(dof), {"units": "1", "long_name": "degrees of "
                                                   f"freedom of {q}_scatter"})
    return stamp(ds, "run-to-run scatter of replicated cases")


def floor(ds: xr.Dataset | None) -> Floor:
    """The fits' floor from a scatter dataset (``None`` or no degrees of freedom: none)."""
    if ds is None or "replicated_case" not in ds.dims or ds.sizes["replicated_case"] == 0:
        return Floor.none("no case was replicated")
    if not all(float(ds[q + "_scatter_dof"]) > 0 for q in QUANTITIES):
        return Floor.none("fewer than two usable packings of every replicated case")
    cases = ", ".join(str(c) for c in ds["replicated_case"].values)
    dof = int(float(ds["mu_scatter_dof"]))
    return Floor(float(ds["mu_scatter"]), float(ds["phi_scatter"]),
                 float(ds["gamma_dot_scatter"]), float(ds["sigma_n_scatter"]),
                 f"run-to-run std of {cases} over their packings ({dof} degrees of freedom)")


def write_scatter(ds: xr.Dataset, path) -> Path:
    return write_netcdf(ds, path)


def open_scatter(path) -> xr.Dataset:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()
