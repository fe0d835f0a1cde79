"""Slow study: dry plane shear of 400 grains at mu_s = 0.4 over I ~ 1e-3 .. 1e-1, the cells of
the workflow's dry target (``simulator.studies.dry_limit``: the campaign's contact law).

Run with ``DRY_SHEAR_STUDY_OUT=DIR NUMBA_NUM_THREADS=1 pytest -m slow
tests/scenes/test_dry_shear_study.py -s`` (about 3 min on one core); it prints the table of mu,
Phi, I with their standard errors and the eq. (B5) check, and writes it to
``$DRY_SHEAR_STUDY_OUT`` (default: a temporary folder) as study.json.

Checks: every case steady over the range of I, mu rising and Phi falling with I, the
quasi-static limit at the paper's mu_c and Phi_c (eqs. 2, 3), eq. (B5) within 10 %, and the
momentum balance between the bulk and the wall. The measured tables, and what moved them:
``docs/records/dry-limit.md``.
"""
import json
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

from simulator.scenes import dry_shear
from simulator.scenes.interface import silent
from simulator.studies import dry_limit

MU_C, PHI_C = 0.280, 0.812  # paper's dry-limit constants (eqs. 2, 3)


@pytest.fixture(scope="module")
def study():
    out = Path(os.environ.get("DRY_SHEAR_STUDY_OUT") or tempfile.mkdtemp(prefix="dry_study_"))
    rows = []
    for target in dry_limit.TARGET_I:  # the workflow's dry sweep, at the campaign's defaults
        cfg = dry_limit.config(target)
        rec = dry_shear.run(cfg, out / cfg.case, progress=silent)
        rows.append({"target_I": target, **rec["summary"], "wall_time": rec["wall_time"]})
    (out / "study.json").write_text(json.dumps(rows, indent=2, default=float))
    print(f"\n{'target':>7} {'I':>9} {'I_sem':>8} {'mu':>7} {'mu_sem':>7} {'phi':>7} "
          f"{'phi_sem':>7} {'q/p':>6} {'B5':>6} {'B5err':>6} {'a_t':>5} {'st_wall':>7} {'st':>7} "
          f"{'Z':>5} {'Z*':>5} steady")
    for r in rows:
        print(f"{r['target_I']:7.0e} {r['I']:9.2e} {r['I_sem']:8.1e} {r['mu']:7.4f} "
              f"{r['mu_sem']:7.4f} {r['phi']:7.4f} {r['phi_sem']:7.4f} {r['q_over_p']:6.3f} "
              f"{r['mu_b5']:6.3f} {r['b5_relative_error']:6.3f} {r['a_t']:5.3f} "
              f"{r['sigma_t_wall']:7.2f} {r['sigma_t']:7.2f} {r['Z']:5.2f} "
              f"{r['Z_no_rattlers']:5.2f} {r['steady']}")
    return rows


@pytest.mark.slow
def test_every_case_is_steady_and_the_range_of_I_is_covered(study):
    for r in study:
        assert r["steady"] == 1, r["target_I"]
    assert study[0]["I"] < 2e-3 and study[-1]["I"] > 5e-2


@pytest.mark.slow
def test_mu_increases_and_phi_decreases_with_I(study):
    lo, hi = study[0], study[-1]
    assert hi["mu"] - lo["mu"] > 3 * np.hypot(hi["mu_sem"], lo["mu_sem"])
    assert lo["phi"] - hi["phi"] > 3 * np.hypot(hi["phi_sem"], lo["phi_sem"])
    assert np.polyfit(np.log([r["I"] for r in study]), [r["mu"] for r in study], 1)[0] > 0


@pytest.mark.slow
def test_quasi_static_limit_matches_paper(study):
    lo = study[0]
    # statistical error (2 SEM) plus a few percent (3 %) for a 400-grain cell
    assert abs(lo["mu"] - MU_C) < 2 * lo["mu_sem"] + 0.03 * MU_C
    assert abs(lo["phi"] - PHI_C) < 2 * lo["phi_sem"] + 0.03 * PHI_C


@pytest.mark.slow
def test_b5_holds_within_10_percent(study):
    bad = {r["target_I"]: round(r["b5_relative_error"], 4) for r in study
           if not abs(r["b5_relative_error"]) < 0.10}
    assert not bad, f"eq. (B5) off by more than 10 % at target I: {bad}"


@pytest.mark.slow
def test_momentum_balance(study):
    for r in study:
        # shear stress inside = stress transmitted by the wall (plus the small kinetic part)
        total = r["sigma_t"] + r["sigma_t_kinetic"]
        assert total == pytest.approx(r["sigma_t_wall"], rel=0.10), r["target_I"]
