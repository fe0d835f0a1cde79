"""Square-array drag with both grain boundaries against Sangani & Acrivos (1982)
(simulator/studies/square_array; the sweep these bounds come from: docs/records/square-array.md).

Reference: the dilute expansion F / (mu U) = 4 pi / (-1/2 ln c - 0.738 + c - 0.887 c^2 +
2.039 c^3) of Sangani & Acrivos (1982, Int. J. Multiphase Flow 8, 193), used up to c = 0.2,
where its truncation is measured at ~1 % (the interpolated boundary converges to ~1.2 % above it
at c = 0.2, and to within 0.05 % of it at c = 0.05 and 0.1).
"""
import numpy as np
import pytest

from simulator.studies import square_array as sq
from simulator.studies.fluid_convergence import observed_order


def summary(d_h, c, boundary):
    return sq.placement_summary([sq.drag_coefficient(d_h, c, p, boundary)
                                 for p in sq.PLACEMENTS])


@pytest.mark.parametrize("c", [0.1, 0.2])
def test_interpolated_drag_is_near_the_reference_wherever_the_disk_sits(c):
    """At d_h = 8 and 16 (measured: mean error +0.03 % and +0.13 % at c = 0.1, +0.9 % and +1.3 %
    at c = 0.2; spread 0.3-1.5 %): within 2 % of the reference (its ~1 % truncation at 0.2
    included) and 2.5 % of spread; the staircase's spread at d_h = 8, c = 0.1 is 5 %."""
    for d_h in (8, 16):
        s = summary(d_h, c, "interpolated")
        print(f"c={c} d_h={s['d_h']:.2f}: error {s['error_mean']:+.4f}, spread {s['spread']:.4f}")
        assert abs(s["error_mean"]) < 0.02
        assert s["spread"] < 0.025


def test_the_staircase_disk_changes_drag_with_its_placement_the_interpolated_one_does_not():
    """c = 0.1, d_h = 8: the staircase's drag changes by 5.2 % as the disk moves by a fraction
    of a node, the interpolated boundary's by 0.29 %; a factor of 3 between them fails the
    comparison if the interpolation were not used (both would then be the staircase)."""
    stair, curved = summary(8, 0.1, "bounce_back"), summary(8, 0.1, "interpolated")
    print(f"spread: bounce_back {stair['spread']:.4f}, interpolated {curved['spread']:.4f}")
    assert stair["spread"] > 3 * curved["spread"]
    assert stair["spread"] > 0.02


def test_interpolated_drag_converges_at_second_order_or_faster():
    """c = 0.05 (the expansion's truncation ~1e-5 there), d_h = 6, 8, 12, 16: measured mean errors
    -0.45 %, -0.35 %, -0.056 %, -0.035 %, a least-squares order of 2.9; accept 1.5 ... 4 (a
    first-order boundary, as the staircase's radius error, gives ~1; the staircase's own errors
    at c = 0.1 do not even fall monotonically: +2.9 %, +1.9 %, +0.2 %, +0.8 % at d_h = 6, 12,
    24, 32)."""
    rows = [summary(d_h, 0.05, "interpolated") for d_h in (6, 8, 12, 16)]
    errors = [r["error_mean"] for r in rows]
    order = observed_order([r["d_h"] for r in rows], np.abs(errors))
    print(f"errors {np.round(errors, 5)}, order {order:.2f}")
    assert 1.5 < order < 4.0
    assert max(abs(e) for e in errors) < 0.01


def test_drag_balances_the_body_force_and_the_fluid_keeps_its_mass():
    """Steady state: the drag (the mean of two steps, simulator.coupling.fixed) equals the body
    force on the fluid nodes (transient left < 1e-9 after 30 relaxation times); the interpolated
    links' mass is returned step by step, so the fluid's mass changes only by the last step's
    link mass (measured 5.6e-8 relative; -4.3e-4 over the same run without the correction)."""
    r = sq.drag_coefficient(8, 0.1, sq.PLACEMENTS[1], "interpolated")
    assert abs(r["balance"]) < 1e-9
    assert abs(r["mass_change"]) < 1e-6


def test_above_the_expansion_range_there_is_no_reference():
    r = sq.drag_coefficient(6, 0.3, (0.0, 0.0), "interpolated")
    assert np.isnan(r["K_reference"]) and np.isnan(r["error"]) and r["K"] > 0


def test_a_boundary_that_does_not_exist_is_refused_by_name():
    with pytest.raises(ValueError, match="boundary"):
        sq.drag_coefficient(6, 0.1, (0.0, 0.0), "curved")
