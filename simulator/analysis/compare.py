"""αv of several campaigns that differ in their numerics (``python -m simulator compare``).

αv of eq. (1) is "a constant that reflects the details of interactions at the particle level"
(Amarsid et al. 2017, Sec. III), and in this model one such detail is a numerical choice: the
gap ``gap_d`` between the contact and the hydrodynamic radius sets how much fluid is squeezed
between neighbours (README). Comparing campaigns run with different numerics therefore needs
two numbers per campaign: αv on the cases it fitted, and αv on the cases that every campaign
fitted, since which cases reach a steady state also depends on the numerics.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from . import fits
from .campaign import open_campaign, shared_numerics
from .lsq import FitError


def _alpha_v(cases: fits.Cases) -> dict:
    try:
        av = fits.determine_alpha_v(cases)
    except FitError as err:
        return {"alpha_v": None, "alpha_v_lower": None, "alpha_v_upper": None, "reason": str(err)}
    return {"alpha_v": av.value, "alpha_v_lower": av.lower, "alpha_v_upper": av.upper,
            "chi2_min": av.chi2_min, "dof": av.dof,
            "chi2_at_paper_alpha_v": fits.joint_chi2(cases, fits.PAPER["alpha_v"][0])}


def compare_campaigns(results_dirs: list[str | os.PathLike]) -> dict:
    """Each ``<dir>/campaign.nc`` -> its numerics that differ between the campaigns, its case
    counts and αv (with the 1σ profile interval of :func:`fits.determine_alpha_v`) on its own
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
        numerics = {k.removeprefix("numerics_"): v for k, v in ds.attrs.items()
                    if k.startswith("numerics_") and k != "numerics_differing"}
        loaded.append((str(d), ds, numerics, fits.select_cases(ds)[0]))
    _, differing = shared_numerics([n for _, _, n, _ in loaded])
    common = set.intersection(*(set(c.case) for *_, c in loaded))
    rows = []
    for d, ds, numerics, cases in loaded:
        shared = cases.take(np.flatnonzero([c in common for c in cases.case]))
        rows.append({
            "results": d, "numerics": {k: numerics.get(k) for k in differing},
            "n_cases": int(ds.sizes.get("case", 0)),
            "n_steady": int((ds["steady"].values == 1).sum()) if "steady" in ds else None,
            "n_fitted": cases.n, "max_Iv_fitted": float(cases.Iv.max()) if cases.n else None,
            "own": _alpha_v(cases), "common": _alpha_v(shared),
        })
    return {"n_common": len(common), "numerics_differing": differing, "campaigns": rows}
