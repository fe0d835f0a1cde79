"""Dry plane shear scene: YAML validation, outputs and their data contract, and a short shear
whose values are checked against the slow study (tests/scenes/test_dry_shear_study.py)."""
import json

import numpy as np
import pytest
import xarray as xr

from simulator.cli import main
from simulator.config import ConfigError
from simulator.scenes import dry_shear
from simulator.scenes import load_scene
from simulator.scenes.interface import silent

#: A cell half the slow study's (200 grains, 10 d long) at I = 1e-2, where the start-up lasts
#: ~0.1 strain (the study's STRAIN comment), sheared 2 strains: about 10 s on one core.
SMALL = dict(n_grains=200, length_x_d=10.0, inertial_number=0.01, strain=2.0,
             sample_strain=0.01, stiffness_ratio=1000.0)
#: The slow study's row at the same target I (400 grains, 3 strains; measured I 8.0e-3):
#: mu 0.2719 +- 0.0060, Phi 0.8145 +- 0.0008 (block sems).
STUDY_MU, STUDY_MU_SEM, STUDY_PHI, STUDY_PHI_SEM = 0.2719, 0.0060, 0.8145, 0.0008
#: The SMALL cell over five packings (seeds 0-4): mu 0.283 +- 0.008, Phi 0.814 +- 0.003 (mean
#: +- std); its run-to-run std is what one packing of it can be expected to scatter by.
SMALL_MU_STD, SMALL_PHI_STD = 0.008, 0.003


def _yaml(tmp_path, text):
    f = tmp_path / "scene.yaml"
    f.write_text(text)
    return f


@pytest.mark.parametrize("text, match", [
    ("scene: dry_shear\ninertial_number: 0.01\nsigma: 3\n", "unknown key 'sigma'"),
    ("scene: dry_shear\ninertial_number: 0.01\nsigma_s: -3\n", "key 'sigma_s' must be > 0"),
    ("scene: dry_shear\ninertial_number: 0.01\nrestitution: 1.5\n", "key 'restitution'"),
    ("scene: dry_shear\ninertial_number: 0.01\nkt_ratio: -0.5\n", "key 'kt_ratio'"),
    ("scene: dry_shear\ninertial_number: 0.01\nn_grains: 1.5\n", "key 'n_grains'"),
    ("scene: dry_shear\n", "exactly one of the keys 'inertial_number' and 'wall_velocity'"),
    ("inertial_number: 0.01\n", "missing key 'scene'"),
    ("scene: wet_shear\n", "key 'scene' = 'wet_shear'"),
])
def test_bad_scene_files_name_the_key(tmp_path, text, match):
    with pytest.raises(ConfigError, match=match):
        load_scene(_yaml(tmp_path, text))


def test_scene_file_loads_into_config(tmp_path):
    scene, cfg = load_scene(_yaml(tmp_path, "scene: dry_shear\nwall_velocity: 0.01\n"))
    assert scene is dry_shear.SCENE and not scene.resumable
    assert cfg.wall_velocity == 0.01 and cfg.n_grains == 400
    assert cfg.kt_ratio == 0.5  # the tangential spring is on by default


def test_thin_cell_refused():
    cfg = dry_shear.Config(**{**SMALL, "n_grains": 60, "strain": 0.5})
    with pytest.raises(ValueError, match="thinner than the exclusion layers"):
        dry_shear.run(cfg, "/nonexistent-never-written", progress=silent)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("dry")
    record = dry_shear.run(dry_shear.Config(**SMALL), out, progress=silent)
    return out, record


def test_outputs_follow_the_data_contract(short_run):
    out, record = short_run
    for name in ("timeseries.nc", "steady.nc"):
        with xr.open_dataset(out / name) as ds:
            assert ds.attrs["Conventions"] == "CF-1.10"
            assert "simulator_version" in ds.attrs and "case_hash" in ds.attrs
            for v in ds.variables.values():
                assert "units" in v.attrs and "long_name" in v.attrs
    with xr.open_dataset(out / "steady.nc") as st:
        for q in ("phi", "mu", "sigma_n", "gamma_dot", "I", "a_c", "Z", "Z_no_rattlers"):
            for suffix in ("", "_std", "_sem"):
                assert np.isfinite(float(st[q + suffix])), q + suffix
        assert st.attrs["sigma_s"] == 100.0
    assert json.loads((out / "run.json").read_text())["case_hash"] == record["case_hash"]


def test_short_shear_carries_the_load_and_matches_the_slow_study(short_run):
    out, record = short_run
    summary = record["summary"]
    # Momentum balance over the steady window: the wall carries sigma_s, and the shear stress it
    # transmits is the one measured inside. Over five packings sigma_n_wall / sigma_s was
    # 0.999-1.005 and sigma_t / sigma_t_wall 0.947-0.997: bounds 2 % and 10 %.
    assert summary["sigma_n_wall"] == pytest.approx(100.0, rel=0.02)
    assert summary["sigma_t"] / summary["sigma_t_wall"] == pytest.approx(1.0, abs=0.10)
    assert summary["steady"] == 1 and summary["homogeneous"] == 1 and summary["gamma_dot"] > 0
    # The values: the slow study's at the same I, within 3 combined sigmas of one packing's
    # run-to-run std and the study's sem (the half-size cell adds no offset beyond them: its
    # five-packing mean lies 0.011 above the study in mu and 0.0005 below in Phi).
    assert abs(summary["mu"] - STUDY_MU) < 3 * np.hypot(SMALL_MU_STD, STUDY_MU_SEM)
    assert abs(summary["phi"] - STUDY_PHI) < 3 * np.hypot(SMALL_PHI_STD, STUDY_PHI_SEM)
    assert 5e-3 < summary["I"] < 1.5e-2  # the imposed 1e-2, as the study measures its own


def test_cli_run_reports_bad_key(tmp_path, capsys):
    assert main(["run", str(_yaml(tmp_path, "scene: dry_shear\nfoo: 1\n")),
                 "--out", str(tmp_path)]) == 2
    assert "unknown key 'foo'" in capsys.readouterr().err


def test_the_dry_shears_files_follow_the_output_contract(short_run, assert_documented,
                                                        assert_cf_compliant):
    out, _ = short_run
    for name in ("steady.nc", "timeseries.nc"):
        with xr.open_dataset(out / name) as ds:
            assert_documented(ds, name)
        assert_cf_compliant(out / name)
