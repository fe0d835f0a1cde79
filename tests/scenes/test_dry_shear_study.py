"""Slow study: dry plane shear of 400 grains at mu_s = 0.4 over I ~ 1e-3 .. 1e-1.

Run with ``DRY_SHEAR_STUDY_OUT=DIR NUMBA_NUM_THREADS=1 pytest -m slow
tests/scenes/test_dry_shear_study.py -s`` (about 2 min on one core); it prints the table of mu,
Phi, I with their standard errors and the eq. (B5) check, and writes it to
``$DRY_SHEAR_STUDY_OUT`` (default: a temporary folder) as study.json.

Status (2026-12-13, defaults kn = 1e3 sigma_s, e = 0.5, zeta_t = 1, kt = kn/2, dt = t_c/50):
with the tangential spring the quasi-static limit PASSES (I = 1.3e-3: mu = 0.276 +- 0.006 against
mu_c = 0.280, Phi = 0.810 +- 0.001 against 0.812; without it, law A10 alone, mu was 0.207 and Phi
0.832; rerun with the current code, kt = 0: 0.214 and 0.829; kt = kn: 0.277 +- 0.006 and 0.814),
so do the trends, the steadiness and the momentum balance. (B5) PASSES over the whole range:
+4.7 % at I = 1.3e-3 ... 9.0e-3, +6.1 % at 2.6e-2, +7.5 % at 8.5e-2, with f0 the mean normal force
as the paper defines it (diagnostics.fabric). With the fitted intercept of <f_n>(theta) as f0, as
before, it was +6.8 ... +11.1 %: the intercept is f0 / (1 + a_c a_n / 2). What remains is first
order: (B5) drops the cross term of the exact Fourier stress, q/p = (a_c + a_n + a_t) / 2 /
(1 + a_c a_n / 2), and the correlation of branch length with force in the polydisperse packing.
theta_c, theta_n and theta_t all lie within 0.09 rad of 3 pi / 4, the major principal direction
of plane shear, as the paper states.
"""
import json
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

from simulator.scenes import dry_shear
from simulator.scenes.interface import silent

MU_C, PHI_C = 0.280, 0.812  # paper's dry-limit constants (eqs. 2, 3)
TARGET_I = (1e-3, 3e-3, 1e-2, 3e-2, 1e-1)
# Shear strain per case. The start-up (wall set to U on a packing at rest) is momentum diffusion
# across the gap H with nu = mu sigma_n / (rho_s gamma_dot), which lasts ~ (H/d)^2 I^2 / mu strain
# units: ~0.1 at I <= 1e-2, ~1 at 3e-2, ~13 at 1e-1 (H ~ 20 d). Measured at 1e-1 with strain 3:
# I still rising (0.02 -> 0.07) and the wall shear stress 50 % above the bulk one; with 30 the
# steady window starts at strain ~6 and the two agree within 2 %.
STRAIN = {1e-3: 3.0, 3e-3: 3.0, 1e-2: 3.0, 3e-2: 10.0, 1e-1: 30.0}


@pytest.fixture(scope="module")
def study():
    out = Path(os.environ.get("DRY_SHEAR_STUDY_OUT") or tempfile.mkdtemp(prefix="dry_study_"))
    rows = []
    for target in TARGET_I:
        cfg = dry_shear.Config(n_grains=400, inertial_number=target, strain=STRAIN[target],
                               case=f"I{target:g}")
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
