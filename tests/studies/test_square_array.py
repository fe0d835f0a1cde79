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


def test_interpolated_drag_converges_to_the_reference_within_its_precision():
    """c = 0.05, d_h = 6, 8, 12, 16. The expansion's coefficients are published to three
    decimals, which leaves it a relative precision of 0.062 % at c = 0.05
    (sq.sangani_acrivos_precision). Measured: mean errors -0.45 %, -0.35 %, -0.056 %, -0.035 %
    (docs/records/square-array.md): from d_h = 12 the boundary's error is within that
    precision, so against this reference its order is not measurable past d_h = 8. Accept < 1 %
    at d_h = 6, 8 and < 2 precisions at 12, 16; the staircase's +0.2 % at d_h = 16 (3.2
    precisions) fails the second."""
    precision = sq.sangani_acrivos_precision(0.05)
    assert 5e-4 < precision < 8e-4
    rows = {d_h: summary(d_h, 0.05, "interpolated") for d_h in (6, 8, 12, 16)}
    errors = {d_h: r["error_mean"] for d_h, r in rows.items()}
    print(f"errors {errors}, precision {precision:.2e}")
    assert abs(errors[6]) < 0.01 and abs(errors[8]) < 0.01
    assert abs(errors[12]) < 2 * precision and abs(errors[16]) < 2 * precision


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
