"""The shear cell's steady-state test (simulator.scenes.shear_cell.outputs.steady_rule) on
synthetic series: a column that still dilates is not steady, even when mu and Phi look stationary."""
import numpy as np

from simulator.scenes.shear_cell.outputs import STEADY_SERIES, steady_rule
from simulator.scenes.shear_cell.settings import Case, Physical, Run

CASE = Case(Physical(), run=Run(ramp_strain=0.5, transient_strain=1.0, averaging_strain=3.0,
                                sample_strain=0.02))
RULE = steady_rule(CASE)


def series(n_strain, drift_wall_d_per_strain=0.0, seed=0):
    """White noise around constant means (sizes as in a water case), the wall drifting."""
    rng = np.random.default_rng(seed)
    strain = 0.02 * (np.arange(int(round(n_strain / 0.02))) + 1)
    n = strain.size
    d = 2.5e-3
    ts = {"strain": strain,
          "mu": 0.3 + 0.05 * rng.standard_normal(n),
          "phi": 0.80 + 0.005 * rng.standard_normal(n),
          "sigma_n": 50.0 + 5.0 * rng.standard_normal(n),
          "wall_height": 23 * d + 0.05 * d * rng.standard_normal(n) + drift_wall_d_per_strain * d * strain}
    assert set(STEADY_SERIES) <= set(ts)
    return ts


# The test is statistical: over noise realisations it must accept most stationary records and
# reject (nearly) every drifting one. Measured over 100 seeds: 88 % of the 4.5-strain stationary
# records, 0 % of the drifting ones and 98 % of the 12-strain records whose creep stopped are
# found steady; the bounds below, over 20 fixed seeds, leave a binomial margin of > 2 sigma.
SEEDS = range(20)


def test_a_stationary_record_is_mostly_found_steady_over_at_least_the_averaging_window():
    found = 0
    for seed in SEEDS:
        ts = series(4.5, seed=seed)
        start = RULE.window_start(ts)
        if start is not None:
            found += 1
            assert ts["strain"][-1] - ts["strain"][start] >= 3.0 - 0.02
    assert found >= 13


def test_a_rising_column_is_not_steady_although_mu_and_phi_are():
    # 0.04 d per strain, the creep of a dilating viscous case: below the wall's own
    # sample-to-sample noise (0.05 d) but 0.12 d over a 3-strain window.
    assert sum(RULE.window_start(series(4.5, 0.04, seed=seed)) is not None for seed in SEEDS) <= 1


def test_once_the_creep_stops_a_longer_record_finds_the_steady_part():
    found = 0
    for seed in SEEDS:
        ts = series(12.0, seed=seed)
        ts["wall_height"] = ts["wall_height"] + 0.04 * 2.5e-3 * np.minimum(ts["strain"], 6.0)
        start = RULE.window_start(ts)
        if start is not None:
            found += 1
            # not in the early creep: the window may take in its last ~2 strains, a rise of
            # <= 0.1 d, which the halves test cannot tell from the wall's noise
            assert ts["strain"][start] >= 3.5
    assert found >= 17


def test_a_record_shorter_than_the_averaging_window_after_the_transient_is_not_steady():
    assert RULE.window_start(series(3.5)) is None


def test_without_a_window_the_last_half_past_the_transient_is_averaged_and_flagged():
    ts = series(4.5, 0.04, seed=0)
    start, is_steady = RULE.averaging_start(ts)
    first = int(np.flatnonzero(ts["strain"] >= 1.5)[0])
    assert not is_steady and start == first + (ts["strain"].size - first) // 2
