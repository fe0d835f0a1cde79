"""The report's μ(Φ) figure and the table of the constants raw and with k: written, drawing the
run's data, and saying why where there is nothing to compare."""

import csv

import matplotlib.pyplot as plt
import pytest
import xarray as xr

from simulator.analysis import definition_figures, definitions

from test_figures import expected, points


def drawn(monkeypatch, campaign_ds, fits_ds):
    kept = []
    monkeypatch.setattr(definition_figures, "_save", lambda f, path: kept.append(f) or path)
    definition_figures.fig7_mu_of_phi(campaign_ds, fits_ds, "unused.png")
    return kept[0]


def test_the_figure_is_written_and_draws_mu_against_phi_and_k_im(
        tmp_path, monkeypatch, synthetic_campaign, synthetic_fits):
    path = definition_figures.fig7_mu_of_phi(synthetic_campaign, synthetic_fits, tmp_path / "f.png")
    assert path.stat().st_size > 5000 and list(tmp_path.iterdir()) == [path]
    c = synthetic_campaign.sel(case=synthetic_fits["case"].values)
    kIm = float(synthetic_fits["I_scale"]) * synthetic_fits["Im"].values
    axes = drawn(monkeypatch, synthetic_campaign, synthetic_fits).get_axes()
    assert expected(c["phi"].values, c["mu"].values) <= points(axes[0])
    assert expected(kIm, c["mu"].values) <= points(axes[1])
    assert expected(kIm, c["phi"].values) <= points(axes[2])
    paper_line = next(line for line in axes[0].get_lines() if line.get_label().startswith("paper"))
    x, y = paper_line.get_data()
    assert y == pytest.approx(definitions.mu_of_phi_paper(x))
    plt.close("all")


def test_without_fits_the_figure_draws_mu_of_phi_and_says_why(monkeypatch, synthetic_campaign):
    failed = xr.Dataset(attrs={"fit_error": "alpha_v: 5 cases; need at least 7 to determine it"})
    few = synthetic_campaign.isel(case=slice(0, 5))
    figure = drawn(monkeypatch, few, failed)
    assert expected(few["phi"].values, few["mu"].values) <= points(figure.get_axes()[0])
    assert "need at least 7" in figure._suptitle.get_text()
    plt.close(figure)


def test_the_table_gives_each_constant_raw_and_in_the_papers_definition(tmp_path, synthetic_fits):
    path = definition_figures.definitions_table(synthetic_fits, tmp_path / "d.csv")
    rows = {r["name"]: r for r in csv.DictReader(path.open())}
    k = float(synthetic_fits["I_scale"])
    assert float(rows["b"]["with_k"]) == pytest.approx(float(synthetic_fits["b"]) * k, rel=1e-5)
    assert float(rows["a"]["with_k"]) == pytest.approx(float(synthetic_fits["a"]) / k, rel=1e-5)
    assert float(rows["mu_c"]["with_k"]) == pytest.approx(float(synthetic_fits["mu_c"]), rel=1e-5)
    # the synthetic campaign is the paper's laws at k = 1: both verdicts agree
    assert rows["b"]["verdict"] == rows["b"]["verdict_with_k"] == "agrees"
    favoured = definitions.favoured_placement(synthetic_fits)
    assert rows[f"placement_{favoured}"]["verdict"].endswith("favoured")


def test_without_fits_the_table_says_why(tmp_path):
    failed = xr.Dataset(attrs={"fit_error": "alpha_v: 5 cases; need at least 7 to determine it"})
    text = definition_figures.definitions_table(failed, tmp_path / "d.csv").read_text()
    assert "not compared: alpha_v: 5 cases" in text


def test_a_fits_file_of_an_earlier_version_gets_the_reason_not_a_key_error(
        tmp_path, synthetic_campaign, synthetic_fits):
    old = synthetic_fits.drop_vars([v for v in synthetic_fits.variables
                                    if v.startswith(("I_scale", "mu_of_phi", "paper_rms"))
                                    or v == "placement"])
    text = definition_figures.definitions_table(old, tmp_path / "d.csv").read_text()
    assert "rerun the fit rule" in text
    assert definition_figures.fig7_mu_of_phi(synthetic_campaign, old, tmp_path / "f.png").exists()


def dry_table():
    """A dry table as the dry target writes it (simulator.studies.dry_limit), made-up values."""
    from simulator.studies import dry_limit
    rows = [{"target_I": t, "I": 1.1 * t, "I_sem": 0.01 * t, "mu": 0.27 + t, "mu_sem": 0.005,
             "phi": 0.81 - 0.3 * t, "phi_sem": 0.001, "steady": 1.0, "wall_time": 10.0}
            for t in dry_limit.TARGET_I]
    return dry_limit.table(rows)


def test_the_dry_limit_is_drawn_at_im_equal_i(monkeypatch, synthetic_campaign, synthetic_fits):
    dry = dry_table()
    kept = []
    monkeypatch.setattr(definition_figures, "_save", lambda f, path: kept.append(f) or path)
    definition_figures.fig7_mu_of_phi(synthetic_campaign, synthetic_fits, "unused.png", dry=dry)
    axes = kept[0].get_axes()
    k = float(synthetic_fits["I_scale"])
    assert expected(dry["phi"].values, dry["mu"].values) <= points(axes[0])
    assert expected(k * dry["I"].values, dry["mu"].values) <= points(axes[1])
    assert expected(k * dry["I"].values, dry["phi"].values) <= points(axes[2])
    plt.close("all")
    from simulator.analysis import figures
    kept.clear()
    monkeypatch.setattr(figures, "_save", lambda f, path: kept.append(f) or path)
    figures.fig3_collapse(synthetic_campaign, synthetic_fits, "unused.png", dry=dry)
    axes = kept[0].get_axes()
    assert expected(dry["I"].values, dry["mu"].values) <= points(axes[0])
    assert expected(dry["I"].values, dry["phi"].values) <= points(axes[1])
    plt.close("all")


def test_the_table_gives_the_dry_limits_distance_from_the_papers_mu_of_phi(tmp_path,
                                                                          synthetic_fits):
    dry = dry_table()
    rows = {r["name"]: r for r in csv.DictReader(definition_figures.definitions_table(
        synthetic_fits, tmp_path / "d.csv", dry=dry).open())}
    diff = dry["mu"].values - definitions.mu_of_phi_paper(dry["phi"].values)
    assert float(rows["dry_mu_of_phi_mean_paper"]["fitted"]) == pytest.approx(diff.mean(), rel=1e-5)
    assert float(rows["dry_mu_of_phi_rms_paper"]["fitted"]) == pytest.approx(
        (diff**2).mean() ** 0.5, rel=1e-5)
