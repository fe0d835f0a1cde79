"""The campaign's cases: the case table, the settings all cases share, the case files."""
import pytest
import yaml

from simulator.cases import load_case_table, shared_settings, write_case_file
from simulator.config import ConfigError
from simulator.scenes.shear_cell.settings import Case, Physical, case_from_mapping


def test_the_case_table_gives_one_physical_case_per_row(tmp_path):
    table = tmp_path / "cases.tsv"
    table.write_text("# a comment\ngroup\teta_f\tgamma_dot\tsigma_s\tdensity_ratio\n"
                     "eta_f\t0.05\t1.0\t50\t2.5\neta_f\t0.2\t1.0\t50\t2.5\n")
    cases = load_case_table(table, rho_f=1000.0, d_mean=2.5e-3)
    assert list(cases) == ["eta0.05_gd1_s50_r2.5", "eta0.2_gd1_s50_r2.5"]
    assert cases["eta0.2_gd1_s50_r2.5"].group == "eta_f"


def test_a_case_listed_twice_or_a_missing_column_is_refused(tmp_path):
    table = tmp_path / "cases.tsv"
    table.write_text("group\teta_f\tgamma_dot\tsigma_s\tdensity_ratio\na\t0.1\t1\t50\t2.5\nb\t0.1\t1\t50\t2.5\n")
    with pytest.raises(ConfigError, match="listed twice"):
        load_case_table(table, 1000.0, 2.5e-3)
    table.write_text("group\teta_f\tgamma_dot\tsigma_s\na\t0.1\t1\t50\n")
    with pytest.raises(ConfigError, match="missing column"):
        load_case_table(table, 1000.0, 2.5e-3)


def test_shared_settings_come_from_the_config_blocks_and_reach_the_case_file(tmp_path):
    settings = shared_settings({"resolution": {"gap_d": 0.25}, "setup": {"n_grains": 60}})
    assert settings["resolution"].gap_d == 0.25 and settings["setup"].n_grains == 60
    physical = Physical(eta_f=0.1, gamma_dot=2.8, sigma_s=50.0, density_ratio=2.5, group="g")
    path = tmp_path / "case.yaml"
    write_case_file(Case(physical, **settings), path)
    data = yaml.safe_load(path.read_text())
    assert data.pop("scene") == "shear_cell"
    assert case_from_mapping(data) == Case(physical, **settings)


def test_the_former_numerics_block_of_a_workflow_config_names_the_new_blocks():
    with pytest.raises(ConfigError, match=r"resolution: \{gap_d: \.\.\.\}.*setup: \{n_grains"):
        shared_settings({"numerics": {"gap_d": 0.25, "n_grains": 60}})
    with pytest.raises(ConfigError, match="resolution.gap_dd"):
        shared_settings({"resolution": {"gap_dd": 0.25}})
