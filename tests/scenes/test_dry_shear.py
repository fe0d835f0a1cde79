"""Dry plane shear scene: YAML validation, outputs and their data contract, a short shear."""
import json

import numpy as np
import pytest
import xarray as xr

from simulator.cli import main
from simulator.config import ConfigError
from simulator.scenes import dry_shear
from simulator.scenes import load_scene
from simulator.scenes.interface import silent

SMALL = dict(n_grains=150, length_x_d=10.0, inertial_number=0.05, strain=0.6,
             sample_strain=0.01, stiffness_ratio=1000.0)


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
    cfg = dry_shear.Config(**{**SMALL, "n_grains": 60})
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


def test_short_shear_is_physical(short_run):
    out, record = short_run
    with xr.open_dataset(out / "timeseries.nc") as ts:
        # the top wall is in equilibrium on average: it carries sigma_s (5 %: wall inertia and
        # fluctuations over 0.6 strain); the contact stress in the volume carries it too (10 %:
        # a 150-grain cell, kinetic stress and wall-layer effects at I ~ 0.05)
        assert float(ts["sigma_n_wall"].mean()) == pytest.approx(100.0, rel=0.05)
        assert float(ts["sigma_n"].mean()) == pytest.approx(100.0, rel=0.1)
        # the shear stress the wall transmits is the one measured inside (momentum balance);
        # 35 %: in this 150-grain cell, 0.3-strain window means of sigma_t scatter by +-25 %
        # (measured) and the start-up accelerates the packing; the slow study checks it tightly
        assert float(ts["sigma_t"].mean()) == pytest.approx(float(ts["sigma_t_wall"].mean()),
                                                            rel=0.35)
        mu = float(ts["mu"].mean())
        phi = float(ts["phi"].mean())
    # broad physical bounds for sheared frictional disks (the slow study tests the values)
    assert 0.15 < mu < 0.6
    assert 0.74 < phi < 0.86
    assert record["summary"]["gamma_dot"] > 0


def test_cli_run_reports_bad_key(tmp_path, capsys):
    assert main(["run", str(_yaml(tmp_path, "scene: dry_shear\nfoo: 1\n")),
                 "--out", str(tmp_path)]) == 2
    assert "unknown key 'foo'" in capsys.readouterr().err
