"""αv of campaigns with different settings, on their own and on their common fitted cases."""
import json

import numpy as np
import pytest

import _synthetic_cases as syn
from simulator import cli
from simulator.analysis import campaign
from simulator.analysis.compare import compare_campaigns


def _campaign(root, alpha_v, gap_d, not_homogeneous=()):
    paths = syn.write_campaign(root, seed=3, alpha_v=alpha_v, settings={"resolution_gap_d": gap_d, "resolution_d_over_dx": 8.0})
    ds = campaign.aggregate(paths)
    ds["homogeneous"].loc[{"case": list(not_homogeneous)}] = 0.0
    campaign.write_campaign(ds, root / "campaign.nc")
    return root


@pytest.fixture(scope="module")
def two(tmp_path_factory):
    a = _campaign(tmp_path_factory.mktemp("gap4"), 0.5, 0.25)
    # Two cases left out of the second campaign only: the common selection must drop them.
    b = _campaign(tmp_path_factory.mktemp("gap8"), 2.0, 0.125, not_homogeneous=("c000", "c001"))
    return compare_campaigns([a, b])


def test_each_campaigns_alpha_v_is_recovered_on_its_own_and_the_common_cases(two):
    n = len(syn.case_parameters())
    assert two["n_common"] == n - 2
    assert two["settings_differing"] == ["resolution_gap_d"]
    for row, alpha_v, gap, fitted in zip(two["campaigns"], (0.5, 2.0), (0.25, 0.125), (n, n - 2)):
        assert row["settings"] == {"resolution_gap_d": gap} and row["n_fitted"] == fitted
        for sel in ("own", "common"):
            got = row[sel]
            # 15 %: what test_fits allows the same synthetic campaign (seed 3) for alpha_v alone
            assert abs(got["alpha_v"] / alpha_v - 1) < 0.15, (sel, got)
            assert got["alpha_v_lower"] < got["alpha_v"] < got["alpha_v_upper"]
    # The paper's alpha_v = 2 is the minimum for the second campaign only.
    first, second = (r["own"] for r in two["campaigns"])
    assert first["chi2_at_paper_alpha_v"] > first["chi2_min"] + 10
    assert second["chi2_at_paper_alpha_v"] < second["chi2_min"] + 1


def test_the_command_prints_json_and_refuses_one_folder(tmp_path, capsys):
    a = _campaign(tmp_path / "a", 1.0, 0.25)
    b = _campaign(tmp_path / "b", 1.0, 0.25)
    assert cli.main(["compare", str(a), str(b)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["settings_differing"] == [] and len(out["campaigns"]) == 2
    assert cli.main(["compare", str(a)]) == 2
    assert "at least two" in capsys.readouterr().err
    assert cli.main(["compare", str(a), str(tmp_path / "nowhere")]) == 2
    assert "no campaign here" in capsys.readouterr().err
