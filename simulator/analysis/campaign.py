"""Cases -> campaign: many per-case ``steady.nc`` files into one Dataset with a ``case`` dimension.

The per-case layout is defined in :mod:`simulator.analysis.layout`. The campaign Dataset has

- dimension ``case``; coordinates ``case`` (id), the four control parameters ``eta_f``,
  ``gamma_dot_imposed``, ``sigma_s``, ``density_ratio`` and ``group``;
- data variables ``rho_f``, ``rho_s``, ``d_mean``, every measured quantity with its ``_std`` and
  ``_sem``, and the run costs ``wall_time``, ``lbm_steps``, ``dem_steps`` (and ``homogeneous``),
  all with ``units`` and ``long_name``;
- a side table of failed or refused cases on dimension ``failed_case`` (coordinate: the case id)
  with string variables ``failure_status`` and ``failure_message``, so the report can list them;
- global attributes ``<kind>_<key>``: the settings (:data:`layout.SETTING_KINDS`) that all cases
  share, so that a campaign file says how it was computed; the keys whose values differ between
  cases are named in ``settings_differing``.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np
import xarray as xr

from . import layout
from simulator.io import stamp, write_netcdf
from .layout import LayoutError

#: run.json statuses that mean the case produced its results.
OK_STATUSES = frozenset({"ok", "done", "success", "succeeded", "completed"})


def _check_units(path: Path, name: str, attrs: Mapping, expected: str | None) -> None:
    units = attrs.get("units")
    if units is None:
        raise LayoutError(f"{path}: variable '{name}' has no 'units' attribute")
    if expected is not None and " ".join(str(units).split()) != expected:
        raise LayoutError(
            f"{path}: variable '{name}' has units '{units}', expected '{expected}'"
        )


def load_case(path: str | os.PathLike) -> tuple[str, str, dict[str, float], dict[str, tuple[float, dict]], dict]:
    """Read and validate one steady.nc.

    Returns ``(case, group, parameters, variables, settings)``: parameters by name in the units
    of ``layout.CASE_PARAMETERS``; variables as name -> (value, attrs) for every 0-d variable;
    settings as the file's ``<kind>_<key>`` attributes (empty if it has none).
    Raises :class:`LayoutError` naming the file and variable on any departure from the layout.
    """
    path = Path(path)
    expected = layout.expected_units()
    with xr.open_dataset(path, engine="netcdf4", decode_times=False) as ds:
        ds.load()
    case = str(ds.attrs.get("case", path.parent.name))
    group = ds.attrs.get("group")
    if group is None:
        raise LayoutError(f"{path}: global attribute 'group' is missing")

    params: dict[str, float] = {}
    for name in layout.CASE_PARAMETERS:
        if name in ds.data_vars:
            _check_units(path, name, ds[name].attrs, expected[name])
            value = ds[name].values
        elif name in ds.attrs:
            value = ds.attrs[name]
        else:
            raise LayoutError(f"{path}: case parameter '{name}' is missing (attribute or variable)")
        try:
            params[name] = float(np.asarray(value).item())
        except (TypeError, ValueError):
            raise LayoutError(f"{path}: case parameter '{name}' = {value!r} is not a number") from None
        if not math.isfinite(params[name]) or params[name] < 0:
            raise LayoutError(f"{path}: case parameter '{name}' = {params[name]} is not finite and >= 0")

    variables: dict[str, tuple[float, dict]] = {}
    for name, da in ds.data_vars.items():
        if name in layout.CASE_PARAMETERS:
            continue
        if da.ndim != 0:
            if name in expected:
                raise LayoutError(f"{path}: variable '{name}' must be 0-d, has dims {da.dims}")
            continue  # profiles and other arrays are not campaign data
        _check_units(path, name, da.attrs, expected.get(name))
        attrs = {"units": " ".join(str(da.attrs["units"]).split()),
                 "long_name": da.attrs.get("long_name", layout.long_name(name))}
        variables[name] = (float(da.values), attrs)

    for q in layout.REQUIRED:
        for suffix in layout.STAT_SUFFIXES:
            if q + suffix not in variables:
                raise LayoutError(f"{path}: required variable '{q + suffix}' is missing")
    settings = {k: _plain(v) for k, v in ds.attrs.items() if layout.is_setting(k)}
    return case, str(group), params, variables, settings


def _plain(value):
    """A netCDF attribute as a Python scalar (numpy scalars compare and print as numbers)."""
    return value.item() if isinstance(value, np.generic) else value


def common_settings(per_case: list[dict]) -> tuple[dict, list[str]]:
    """The settings attributes equal in every case, and the keys that differ (or are
    missing from some case)."""
    keys = sorted(set().union(*per_case)) if per_case else []
    shared = {k: per_case[0][k] for k in keys
              if all(k in n and n[k] == per_case[0][k] for n in per_case)}
    return shared, [k for k in keys if k not in shared]


def read_failures(paths: Iterable[str | os.PathLike]) -> list[dict[str, str]]:
    """Failed or refused cases from ``run.json`` and ``failed.json`` files.

    Accepted shapes (each file one of):

    - a run record ``{"case": id, "status": s, "message": m}`` (``case`` defaults to the file's
      folder name); statuses in ``OK_STATUSES`` are not failures and are skipped;
    - a list of such records (``status`` defaults to ``"failed"``);
    - a mapping ``{case id: message}``.

    Returns records ``{"case", "status", "message"}`` in file order.
    """
    out: list[dict[str, str]] = []
    for p in paths:
        p = Path(p)
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise LayoutError(f"{p}: cannot read failure record: {exc}") from None
        if isinstance(data, dict) and ("status" in data or "case" in data):
            records = [dict(data, case=data.get("case", p.parent.name))]
        elif isinstance(data, list):
            records = data
        elif isinstance(data, dict):
            records = [{"case": k, "message": v} for k, v in data.items()]
        else:
            raise LayoutError(f"{p}: failure record must be an object or a list, got {type(data).__name__}")
        for rec in records:
            if not isinstance(rec, dict) or "case" not in rec:
                raise LayoutError(f"{p}: failure record without 'case': {rec!r}")
            status = str(rec.get("status", "failed"))
            if status.lower() in OK_STATUSES:
                continue
            out.append({"case": str(rec["case"]), "status": status,
                        "message": str(rec.get("message", rec.get("error", "")))})
    return out


def aggregate(
    steady_paths: Iterable[str | os.PathLike],
    failure_paths: Iterable[str | os.PathLike] = (),
    failures: Iterable[Mapping[str, str]] = (),
) -> xr.Dataset:
    """All steady.nc -> the campaign Dataset (layout in this module's docstring).

    ``failure_paths`` are run.json / failed.json files read by :func:`read_failures`;
    ``failures`` are records given directly. A case id that is both among the results and among
    the failures, or twice among the results, is an error: the input is contradictory.
    """
    steady_paths = [Path(p) for p in steady_paths]
    fails = read_failures(failure_paths) + [
        {"case": str(f["case"]), "status": str(f.get("status", "failed")),
         "message": str(f.get("message", ""))} for f in failures
    ]

    cases = [load_case(p) for p in steady_paths]
    ids = [c[0] for c in cases]
    seen: dict[str, Path] = {}
    for cid, p in zip(ids, steady_paths):
        if cid in seen:
            raise LayoutError(f"{p}: case id '{cid}' already read from {seen[cid]}")
        seen[cid] = p
    for f in fails:
        if f["case"] in seen:
            raise LayoutError(
                f"case '{f['case']}' is listed as {f['status']} but has results in {seen[f['case']]}"
            )

    # Union of variables over cases; a variable's units must agree between files.
    var_attrs: dict[str, dict] = {}
    for (cid, _, _, variables, _), p in zip(cases, steady_paths):
        for name, (_, attrs) in variables.items():
            if name in var_attrs and var_attrs[name]["units"] != attrs["units"]:
                raise LayoutError(
                    f"{p}: variable '{name}' has units '{attrs['units']}' but other cases use "
                    f"'{var_attrs[name]['units']}'"
                )
            var_attrs.setdefault(name, attrs)

    n = len(cases)
    coords: dict[str, tuple] = {"case": ("case", np.array(ids, dtype=object),
                                         {"long_name": "case identifier"})}
    data_vars: dict[str, tuple] = {}
    for name, (units, lname) in layout.CASE_PARAMETERS.items():
        values = np.array([c[2][name] for c in cases], dtype=float)
        target = coords if name in layout.CONTROL_PARAMETERS else data_vars
        target[name] = ("case", values, {"units": units, "long_name": lname})
    coords["group"] = ("case", np.array([c[1] for c in cases], dtype=object),
                       {"long_name": "campaign group"})

    missing: list[str] = []
    for name in sorted(var_attrs, key=_variable_order):
        values = np.array([c[3].get(name, (np.nan,))[0] for c in cases], dtype=float)
        absent = [cid for cid, c in zip(ids, cases) if name not in c[3]]
        if absent:
            missing.append(f"{name}: {', '.join(absent)}")
        data_vars[name] = ("case", values, dict(var_attrs[name]))

    ds = xr.Dataset(data_vars, coords=coords)
    ds = ds.assign_coords(
        failed_case=("failed_case", np.array([f["case"] for f in fails], dtype=object),
                     {"long_name": "identifier of a failed or refused case"})
    )
    ds["failure_status"] = ("failed_case", np.array([f["status"] for f in fails], dtype=object),
                            {"long_name": "status of the failed or refused case"})
    ds["failure_message"] = ("failed_case", np.array([f["message"] for f in fails], dtype=object),
                             {"long_name": "message of the failed or refused case"})
    ds.attrs["n_cases"] = n
    ds.attrs["n_failed"] = len(fails)
    ds.attrs["missing_variables"] = "; ".join(missing)
    shared, differing = common_settings([c[4] for c in cases])
    ds.attrs.update(shared)
    ds.attrs["settings_differing"] = ", ".join(differing)
    return stamp(ds, "LBM-DEM visco-inertial campaign: steady-state statistics per case")


def _variable_order(name: str) -> tuple[int, str]:
    """Known quantities first in DATA.md order (each followed by _std, _sem), then the rest."""
    known = [q + s for q in layout.QUANTITIES for s in layout.STAT_SUFFIXES] + list(layout.COSTS)
    return (known.index(name), "") if name in known else (len(known), name)


def write_campaign(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write the campaign Dataset atomically (strings as netCDF variable-length strings)."""
    return write_netcdf(ds, path)


def open_campaign(path: str | os.PathLike) -> xr.Dataset:
    """Read a campaign.nc back into memory (the file is closed on return)."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def failures_table(ds: xr.Dataset) -> list[dict[str, str]]:
    """The failed/refused cases of a campaign Dataset as records (case, status, message)."""
    if "failed_case" not in ds.dims:
        return []
    return [
        {"case": str(c), "status": str(s), "message": str(m)}
        for c, s, m in zip(ds["failed_case"].values, ds["failure_status"].values,
                           ds["failure_message"].values)
    ]


def aggregate_statuses(status_paths: Iterable[str | os.PathLike]) -> xr.Dataset:
    """The campaign from the workflow's per-case ``status.json`` records.

    A case with status ``ok`` contributes the ``steady.nc`` beside its record; any other status
    (``refused``, ``failed``) goes to the failure table with its message and log path.
    """
    steady_paths, failures = [], []
    for p in map(Path, status_paths):
        record = json.loads(p.read_text())
        if record.get("status") == "ok":
            steady = p.with_name("steady.nc")
            if not steady.exists():
                raise LayoutError(f"{p}: status ok but {steady} is missing; rerun the case")
            steady_paths.append(steady)
        else:
            message = str(record.get("message", ""))
            if record.get("log"):
                message = f"{message} (log: {record['log']})"
            failures.append({"case": str(record.get("case", p.parent.name)),
                             "status": str(record.get("status", "failed")), "message": message})
    return aggregate(steady_paths, failures=failures)
