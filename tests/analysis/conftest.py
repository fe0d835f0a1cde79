import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # for _synthetic_cases

import _synthetic_cases as syn  # noqa: E402

from simulator.analysis import campaign, fits  # noqa: E402
from simulator.analysis.scatter import Floor  # noqa: E402


SYNTHETIC_FLOOR = Floor(mu=1e-3, phi=2e-4, gamma_dot_rel=float("nan"), sigma_n_rel=float("nan"),
                        source="synthetic: well below the noise")


@pytest.fixture(scope="session")
def synthetic_paths(tmp_path_factory):
    """The synthetic campaign (paper's constants, αv = 2) written once as real steady.nc files."""
    return syn.write_campaign(tmp_path_factory.mktemp("synthetic"))


@pytest.fixture(scope="session")
def synthetic_campaign(synthetic_paths):
    return campaign.aggregate(synthetic_paths)


@pytest.fixture(scope="session")
def synthetic_fits(synthetic_campaign):
    # 40 resamples: enough for a bootstrap std to ~±11 % (1/sqrt(2·40)), cheap enough (~3 s).
    # The synthetic sem is the exact noise, so the floor only has to keep weights bounded: one
    # well below that noise (the campaign's floor is the run-to-run scatter of real cases).
    return fits.fit_campaign(synthetic_campaign, n_boot=40, seed=1, floor=SYNTHETIC_FLOOR)
