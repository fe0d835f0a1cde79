"""αv of several campaigns that differ in their settings (``python -m simulator compare``).

αv of eq. (1) is "a constant that reflects the details of interactions at the particle level"
(Amarsid et al. 2017, Sec. III), and in this model one such detail is a numerical choice: the
gap ``gap_d`` between the contact and the hydrodynamic radius sets how much fluid is squeezed
between neighbours (README). Comparing campaigns run with different settings therefore needs
two numbers per campaign: αv on the cases it fitted, and αv on the cases that every campaign
fitted, since which cases reach a steady state also depends on the settings.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from . import fitting, scatter
from .campaign import common_settings, open_campaign
from .layout import is_setting
from .lsq import FitError
from .paper import PAPER


def _alpha_v(cases: fitting.Cases) -> dict:
    try:
        av = fitting.determine_alpha_v(cases)
    except FitError as err:
        return {"alpha_v": None, "alpha_v_lower": None, "alpha_v_upper": None, "reason": str(err)}
    return {"alpha_v": av.value, "alpha_v_lower": av.lower, "alpha_v_upper": av.upper,
            "chi2_min": av.chi2_min, "dof": av.dof,
            "chi2_at_paper_alpha_v": fitting.joint_chi2(cases, PAPER["alpha_v"][0])}


def compare_campaigns(results_dirs: list[str | os.PathLike]) -> dict:
    """Each ``<dir>/campaign.nc`` (with its ``scatter.nc``, the run-to-run scatter, where there
    is one) -> its settings that differ between the campaigns, its case
    counts and αv (with the 1σ profile interval of :func:`fitting.determine_alpha_v`) on its own
    fitted cases (``own``) and on the cases fitted in all of them (``common``)."""
    if len(results_dirs) < 2:
        raise ValueError(f"compare needs at least two results folders, got {len(results_dirs)}")
    loaded = []
    for d in results_dirs:
        path = Path(d) / "campaign.nc"
        if not path.exists():
            raise FileNotFoundError(f"{path}: no campaign here; run the campaign (or its "
                                    "aggregate rule) with this results folder first")
        ds = open_campaign(path)
        settings = {k: v for k, v in ds.attrs.items() if is_setting(k)}
        scatter_path = Path(d) / "scatter.nc"
        floor = scatter.floor(scatter.open_scatter(scatter_path) if scatter_path.exists() else None)
        loaded.append((str(d), ds, settings, fitting.select_cases(ds, floor)[0]))
    _, differing = common_settings([n for _, _, n, _ in loaded])
    common = set.intersection(*(set(c.case) for *_, c in loaded))
    rows = []
    for d, ds, settings, cases in loaded:
        shared = cases.take(np.flatnonzero([c in common for c in cases.case]))
        rows.append({
            "results": d, "settings": {k: settings.get(k) for k in differing},
            "n_cases": int(ds.sizes.get("case", 0)),
            "n_steady": int((ds["steady"].values == 1).sum()) if "steady" in ds else None,
            "n_fitted": cases.n, "max_Iv_fitted": float(cases.Iv.max()) if cases.n else None,
            "own": _alpha_v(cases), "common": _alpha_v(shared),
        })
    return {"n_common": len(common), "settings_differing": differing, "campaigns": rows}
