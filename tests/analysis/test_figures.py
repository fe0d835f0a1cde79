"""The report's figures and tables: each file is written, and each figure draws the run's data."""

import csv

import matplotlib.pyplot as plt
import numpy as np
import pytest

from simulator import rheology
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


def drawn(monkeypatch, fig, campaign_ds, fits_ds):
    """The figure ``fig`` draws, kept open instead of saved."""
    kept = []
    monkeypatch.setattr(figures, "_save", lambda f, path: kept.append(f) or path)
    fig(campaign_ds, fits_ds, "unused.png")
    return kept[0]


def points(ax) -> set[tuple[float, float]]:
    """The (x, y) of every marker drawn on ``ax`` (data points, not the curves), rounded."""
    out = set()
    for line in ax.get_lines():
        if line.get_marker() in (None, "None", "", " ") or line.get_linestyle() not in ("None", "", " "):
            continue
        out |= {(round(float(x), 12), round(float(y), 12)) for x, y in zip(*line.get_data())}
    return out


def expected(x, y) -> set[tuple[float, float]]:
    return {(round(float(a), 12), round(float(b), 12)) for a, b in zip(x, y)}


def test_every_figure_draws_the_runs_data(monkeypatch, synthetic_campaign, synthetic_fits):
    """The markers of Figs. 2-6 are exactly the fitted cases' values in campaign.nc, against
    the per-case I, Iv, Im of fits.nc: a figure that drew another column (a _std, a stale
    file, the wrong case set) fails here."""
    c = synthetic_campaign.sel(case=synthetic_fits["case"].values)
    f = synthetic_fits
    cases = {
        figures.fig2_control_parameters: [(f["I"], c["mu"]), (f["Iv"], c["mu"]),
                                          (f["I"], c["phi"]), (f["Iv"], c["phi"])],
        figures.fig3_collapse: [(f["Im"], c["mu"]), (f["Im"], c["phi"])],
        figures.fig4_viscosities: [(c["phi"], f["cn"]), (c["phi"], f["ct"])],
        figures.fig5_anisotropies: [(f["Im"], c["mu"])],
        figures.fig6_coordination: [(f["Im"], c["Z"])],
    }
    for fig, panels in cases.items():
        figure = drawn(monkeypatch, fig, synthetic_campaign, synthetic_fits)
        axes = figure.get_axes()
        for k, (x, y) in enumerate(panels):
            assert expected(x.values, y.values) <= points(axes[k]), (fig.__name__, k)
        plt.close(figure)
    # eq. (8) beside mu in Fig. 5, from the anisotropies of the same cases
    figure = drawn(monkeypatch, figures.fig5_anisotropies, synthetic_campaign, synthetic_fits)
    eq8 = rheology.mu_from_anisotropies(c["a_c"].values, c["a_n"].values, c["a_t"].values)
    assert expected(f["Im"].values, eq8) <= points(figure.get_axes()[0])
    plt.close(figure)


def test_the_fitted_curve_of_fig3_is_eq2_with_the_fitted_constants(monkeypatch, synthetic_campaign,
                                                                    synthetic_fits):
    figure = drawn(monkeypatch, figures.fig3_collapse, synthetic_campaign, synthetic_fits)
    fit_line = next(line for line in figure.get_axes()[0].get_lines()
                    if line.get_label().startswith("fit"))
    x, y = fit_line.get_data()
    consts = [float(synthetic_fits[n]) for n in ("mu_c", "delta_mu", "b")]
    np.testing.assert_allclose(y, rheology.mu_of_Im(np.asarray(x), *consts), rtol=1e-12)
    plt.close(figure)


def test_without_fits_each_figure_draws_its_own_data_and_says_what_it_lacks(
        monkeypatch, tmp_path, synthetic_campaign):
    """Five cases: too few to fit. Each of Figs. 2-6 still draws its own quantities (five
    distinct files), with Im at the paper's alpha_v, and its title names why no curve is fitted."""
    import hashlib

    import xarray as xr

    few = synthetic_campaign.isel(case=slice(0, 5))
    failed = xr.Dataset(attrs={"fit_error": "alpha_v: 5 cases; need at least 7 to determine it"})
    digests = set()
    for fig in FIGURES:
        path = fig(few, failed, tmp_path / f"{fig.__name__}.png")
        digests.add(hashlib.sha256(path.read_bytes()).hexdigest())
    assert len(digests) == len(FIGURES)
    figure = drawn(monkeypatch, figures.fig3_collapse, few, failed)
    assert "need at least 7" in figure._suptitle.get_text()
    Im = rheology.visco_inertial_number(few["I"].values, few["Iv"].values, 2.0)
    assert expected(Im, few["mu"].values) <= points(figure.get_axes()[0])
    assert not any(line.get_label().startswith("fit") for line in figure.get_axes()[0].get_lines())
    plt.close(figure)
