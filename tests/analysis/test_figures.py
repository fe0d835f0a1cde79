"""The report's figures and tables are written (one non-empty file per function)."""

import csv

import pytest

from simulator.analysis import campaign, figures

FIGURES = [figures.fig2_control_parameters, figures.fig3_collapse, figures.fig4_viscosities,
           figures.fig5_anisotropies, figures.fig6_coordination]


@pytest.mark.parametrize("fig", FIGURES, ids=lambda f: f.__name__)
def test_figure_is_written(tmp_path, synthetic_campaign, synthetic_fits, fig):
    path = fig(synthetic_campaign, synthetic_fits, tmp_path / f"{fig.__name__}.png")
    assert path.exists() and path.stat().st_size > 5000  # a real plot, not an empty canvas
    assert list(tmp_path.iterdir()) == [path]  # no temporary left


def test_constants_table(tmp_path, synthetic_fits):
    path = figures.constants_table(synthetic_fits, tmp_path / "constants.csv")
    rows = {r["name"]: r for r in csv.DictReader(path.open())}
    assert rows["mu_c"]["paper"] == "0.28" and rows["mu_c"]["verdict"] == "agrees"
    assert {"alpha_v", "phi_c", "a", "b", "delta_mu", "cn_exponent", "collapse_rms_Im_mu"} <= set(rows)
    assert float(rows["mu_slope"]["paper"]) == pytest.approx(0.783 / 0.246)
    assert float(rows["mu_slope"]["fitted"]) == pytest.approx(float(synthetic_fits["mu_slope"]))


def test_constants_table_says_not_determined_rather_than_agrees(tmp_path, synthetic_fits):
    # delta_mu nominally inside its tolerance but with an error of 2.3 (the default campaign of
    # 0.5.0: 0.68 +- 2.3 against 0.783 +- 30 %): the table must not call it agreement
    f = synthetic_fits.copy()
    f["delta_mu"] = 0.68
    f["delta_mu_err"] = 2.3
    rows = {r["name"]: r for r in csv.DictReader(figures.constants_table(f, tmp_path / "c.csv").open())}
    assert rows["delta_mu"]["verdict"].startswith("not determined: its error 2.3 exceeds the tolerance's half-width 0.235")
    assert rows["mu_c"]["verdict"] == "agrees"


def test_cost_and_failure_tables(tmp_path, synthetic_paths):
    ds = campaign.aggregate(synthetic_paths[:4], failures=[
        {"case": "c9", "status": "refused", "message": "Mach 0.2 above 0.1"}])
    cost = figures.cost_table(ds, tmp_path / "cost.csv")
    lines = cost.read_text().splitlines()
    assert lines[0].startswith("case,group,eta_f [Pa s]") and "wall_time [s]" in lines[0]
    assert len(lines) == 5
    fail = figures.failures_csv(ds, tmp_path / "failures.csv")
    rows = list(csv.DictReader(fail.open()))
    assert rows == [{"case": "c9", "status": "refused", "message": "Mach 0.2 above 0.1"}]
