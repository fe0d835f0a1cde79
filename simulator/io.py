"""netCDF output through xarray, with the data contract of docs/data.md, written atomically.

Every data variable must carry ``units`` (UDUNITS spelling, "1" for dimensionless) and
``long_name``; files carry ``Conventions = "CF-1.10"``, a ``title``, ``history``, ``source``,
``references``, ``simulator_version`` and, when given, the ``case_hash`` of the configuration
that produced them (the CF checker of tests/test_io.py finds no issue). ``history`` names the
package version, not a time: a rerun of the same case writes the same file. Files are written under a temporary name in
the destination folder and moved into place with ``os.replace``, so a reader (or a workflow
engine checking for outputs) never sees a half-written file.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import xarray as xr

from simulator import __version__

CONVENTIONS = "CF-1.10"
SOURCE = ("immersed-granular-rheology (python package simulator): 2D lattice-Boltzmann (D2Q9 MRT) "
          "fluid coupled to a discrete element model of polydisperse disks")
REFERENCES = ("Amarsid, Delenne, Mutabaruka, Monerie, Perales, Radjai, Viscoinertial regime of "
              "immersed granular flows, Phys. Rev. E 96, 012901 (2017), "
              "https://doi.org/10.1103/PhysRevE.96.012901")


def variable(dims, data, units: str, long_name: str) -> xr.Variable:
    """An xarray variable with the two attributes every output variable must have."""
    return xr.Variable(dims, np.asarray(data), attrs={"units": units, "long_name": long_name})


def add_statistics(ds: xr.Dataset, name: str, mean, std, sem, units: str, long_name: str) -> None:
    """Add ``name``, ``name_std`` and ``name_sem`` (the steady-state triplet) to ``ds``: the time
    mean, with the other two as its ancillary variables."""
    window = "(over the averaging window)"
    ds[name] = variable((), mean, units, long_name)
    ds[name].attrs.update(cell_methods=f"time: mean {window}",
                          ancillary_variables=f"{name}_std {name}_sem")
    ds[name + "_std"] = variable((), std, units, f"standard deviation of {long_name}")
    ds[name + "_std"].attrs["cell_methods"] = f"time: standard_deviation {window}"
    ds[name + "_sem"] = variable((), sem, units, f"standard error of the mean of {long_name}")
    ds[name + "_sem"].attrs["comment"] = "block averaging over the window (Flyvbjerg & Petersen 1989)"


def time_variable(times) -> xr.Variable:
    """The ``time`` coordinate of a series: simulated time [s], CF's time axis."""
    v = variable(("time",), times, "s", "simulated time")
    v.attrs.update(standard_name="time", axis="T")
    return v


def series_dataset(ts: dict, quantities: dict, attrs: dict, strain_long_name: str) -> xr.Dataset:
    """A run's time series: coordinate ``time`` [s], ``strain`` and each quantity of
    ``quantities`` (name -> (units, long_name)), one value per sample, from ``ts`` (name ->
    array)."""
    ds = xr.Dataset(coords={"time": time_variable(ts["time"])}, attrs=attrs)
    ds["strain"] = variable(("time",), ts["strain"], "1", strain_long_name)
    add_series(ds, ts, quantities)
    return ds


def add_series(ds: xr.Dataset, ts: dict, quantities: dict) -> None:
    """Add each quantity of ``quantities`` from ``ts`` to ``ds`` along ``time``."""
    for name, (units, long_name) in quantities.items():
        ds[name] = variable(("time",), ts[name], units, long_name)


def add_profile(ds: xr.Dataset, profiles, long_name: str) -> None:
    """Add ``profile_u`` (time, slice) [m s-1], the velocity profile on slices evenly spread over
    the control volume, with the coordinate ``slice`` (slice centre over its height)."""
    n = np.asarray(profiles).shape[1]
    eta = (np.arange(n) + 0.5) / n
    ds.coords["slice"] = variable(("slice",), eta, "1", "slice centre over the control-volume height")
    ds["profile_u"] = variable(("time", "slice"), profiles, "m s-1", long_name)


def statistics_dataset(stats: dict, quantities: dict, extra: dict, attrs: dict,
                       window_s: tuple[float, float]) -> tuple[xr.Dataset, dict]:
    """(steady.nc dataset, summary): ``name``, ``name_std``, ``name_sem`` of every quantity of
    ``quantities`` from ``stats`` (name -> (mean, std, sem)), then the 0-d ``extra`` variables
    (name -> (value, units, long_name[, attributes])). The summary maps each quantity and its
    ``_sem``, and each extra variable, to its value (the run record's ``summary``).
    ``window_s``: the simulated times the averaging window spans; its middle is the scalar
    coordinate ``time`` the statistics' ``cell_methods`` refer to."""
    ds = xr.Dataset(coords={"time": variable((), 0.5 * (window_s[0] + window_s[1]), "s",
                                             "middle of the averaging window (simulated time)")},
                    attrs=attrs)
    summary = {}
    for name, (units, long_name) in quantities.items():
        mean, std, sem = stats[name]
        add_statistics(ds, name, mean, std, sem, units, long_name)
        summary[name], summary[name + "_sem"] = mean, sem
    for name, (value, units, long_name, *more) in extra.items():
        ds[name] = variable((), value, units, long_name)
        ds[name].attrs.update(*more)
        summary[name] = value
    return ds, summary


def case_hash(config: dict) -> str:
    """Stable short hash of a configuration mapping (sorted-key JSON, SHA-256, 16 hex digits)."""
    text = json.dumps(config, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def check_contract(ds: xr.Dataset) -> None:
    """Refuse a dataset with a variable lacking ``units`` or ``long_name`` (names them); text
    variables need only ``long_name``."""
    for name, v in {**ds.data_vars, **ds.coords}.items():
        # Text (case ids, groups, messages) has no unit in CF; it still needs a long_name.
        required = ("long_name",) if v.dtype.kind in "OSU" else ("units", "long_name")
        missing = [a for a in required if a not in v.attrs]
        if missing:
            raise ValueError(f"variable {name!r} lacks attribute(s) {missing}; every output "
                             "variable needs units and long_name (DATA.md)")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; on success it replaces ``path`` (os.replace is
    atomic within one filesystem, hence the same folder), on failure it is removed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        # mkstemp creates 0600 files; give the result the permissions a plain open() would
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def stamp(ds: xr.Dataset, title: str | None = None, case_hash_value: str | None = None) -> xr.Dataset:
    """Set the global attributes every output carries: CF conventions, title, history, source,
    references, package version, and optionally the case hash. Modifies and returns ``ds``."""
    ds.attrs["Conventions"] = CONVENTIONS
    ds.attrs["simulator_version"] = __version__
    if title is not None:
        ds.attrs["title"] = title
    ds.attrs.setdefault("title", f"{ds.attrs.get('scene', 'simulator')} output "
                                 f"{ds.attrs.get('case', '')}".strip())
    ds.attrs["history"] = f"written by simulator {__version__}"
    ds.attrs["source"] = SOURCE
    ds.attrs["references"] = REFERENCES
    if case_hash_value is not None:
        ds.attrs["case_hash"] = case_hash_value
    return ds


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike, case_hash_value: str | None = None,
                 ) -> Path:
    """Write ``ds`` to ``path`` atomically, stamped, after checking the units contract."""
    ds = stamp(ds.copy(), case_hash_value=case_hash_value)
    check_contract(ds)
    # CF: a coordinate has no missing values, so no _FillValue
    encoding = {name: {"_FillValue": None} for name in ds.coords if ds[name].dtype.kind == "f"}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
    return Path(path)


def write_json(obj: dict, path: str | os.PathLike) -> Path:
    """Atomic JSON write (run records)."""
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        json.dump(obj, fh, indent=2, default=float)
    return Path(path)


def write_text(text: str, path: str | os.PathLike) -> Path:
    """Atomic text write (the report's tables)."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    return Path(path)
