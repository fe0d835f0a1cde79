"""The fluid and coupling error-against-run-time benchmarks (simulator/studies/fluid_convergence)."""
import math

import numpy as np
import pytest

from simulator.studies import fluid_convergence as fc


def test_taylor_green_converges_at_second_order_in_diffusive_scaling():
    # Measured 2.6e-4 at N = 32 and 6.6e-5 at N = 64: a ratio of 3.9 for order 2 (ratio 4);
    # 3 < ratio < 5.5 accepts orders 1.6 ... 2.5 and fails a first-order or stalled scheme.
    e32, e64 = fc.taylor_green(32), fc.taylor_green(64)
    assert 3.0 < e32 / e64 < 5.5


def test_poiseuille_is_exact_to_round_off():
    # MRT with Lambda = 3/16 reproduces the parabola exactly: measured 5e-14 at N = 8
    assert fc.poiseuille(8) < fc.ROUND_OFF


def test_drag_error_at_d8_is_the_staircase_error():
    # Same set-up as tests/coupling/test_drag.py: +4.3 % against Sangani & Acrivos at d/dx = 8;
    # the staircase disk's radius error of a fifth of a node bounds it by 6 %
    assert 0.01 < fc.drag(8) < 0.06


def test_observed_order_of_synthetic_errors():
    levels = np.array([8, 16, 32, 64])
    assert fc.observed_order(levels, 3.0 * levels ** -2.0) == pytest.approx(2.0)
    assert math.isnan(fc.observed_order(levels, np.full(4, 1e-14)))  # round-off: no order


def test_the_order_leaves_out_levels_within_the_references_precision():
    """4e-3, 1e-3 then 2e-4 against a reference known to 2e-4: the last level is within twice
    the precision and would bend a second order to 2.16; without the first two, no order."""
    levels, errors = np.array([8, 16, 32]), np.array([4e-3, 1e-3, 2e-4])
    assert fc.observed_order(levels, errors, np.full(3, 2e-4)) == pytest.approx(2.0)
    assert fc.observed_order(levels, errors) == pytest.approx(2.16, abs=0.01)
    assert math.isnan(fc.observed_order(levels, errors, np.full(3, 1e-3)))


def test_the_drag_references_precision_is_that_of_its_published_digits():
    # 5e-4 on a denominator of ~1.0 at the benchmark's c ~ 0.03-0.04
    assert 4e-4 < fc.drag_precision(8) < fc.drag_precision(32) < 7e-4


def test_run_benchmark_times_each_level_and_refuses_non_finite(monkeypatch):
    rows = fc.run_benchmark("poiseuille", levels=(4, 8))
    assert [r["level"] for r in rows] == [4, 8]
    assert all(r["wall_time_s"] > 0 and r["error"] < fc.ROUND_OFF for r in rows)
    assert all(r["reference_precision"] == 0.0 for r in rows)  # an exact reference
    monkeypatch.setitem(fc.BENCHMARKS, "poiseuille", lambda n: float("nan"))
    with pytest.raises(FloatingPointError, match="poiseuille at level 4"):
        fc.run_benchmark("poiseuille", levels=(4,))
