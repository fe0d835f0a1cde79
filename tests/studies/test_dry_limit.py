"""The dry limit of the campaign's DEM: the cells carry the campaign's contact law, a job writes
its row and results, and the table follows the output contract. The sweep itself, with its
physics checks, is the slow ``tests/scenes/test_dry_shear_study.py``."""
import json

import numpy as np
import pytest

from simulator.dem.contacts import damping_ratio
from simulator.scenes.shear_cell.settings import Material
from simulator.studies import dry_limit


def test_a_dry_cell_has_the_campaigns_contact_law():
    cfg = dry_limit.config(1e-2, {"mu_s": 0.3, "restitution": 0.7, "kt_ratio": 0.25})
    assert (cfg.mu_s, cfg.mu_wall, cfg.restitution, cfg.kt_ratio) == (0.3, 0.3, 0.7, 0.25)
    assert cfg.stiffness_ratio == Material().stiffness_ratio  # omitted: the shear cell's default
    # the shear cell's null tangential damping is the normal damping ratio of the restitution
    assert cfg.zeta_t == pytest.approx(damping_ratio(0.7))
    assert dry_limit.config(1e-2, {"zeta_t": 0.3}).zeta_t == 0.3
    assert (cfg.inertial_number, cfg.strain, cfg.n_grains) == (1e-2, dry_limit.STRAIN[1e-2], 400)
    small = dry_limit.config(1e-1, None, {"n_grains": 60, "length_x_d": 8.0, "strain_factor": 0.1})
    assert (small.n_grains, small.length_x_d) == (60, 8.0)
    assert small.strain == pytest.approx(0.1 * dry_limit.STRAIN[1e-1])


def test_an_unknown_target_or_material_key_is_refused():
    with pytest.raises(ValueError, match="not one of"):
        dry_limit.config(0.5)
    with pytest.raises(TypeError, match="mu_x"):
        dry_limit.config(1e-2, {"mu_x": 0.4})


def test_a_job_writes_its_row_and_results_and_the_table_its_units(tmp_path, assert_documented):
    cell = {"n_grains": 80, "length_x_d": 6.0, "strain_factor": 0.05}
    rows = []
    for target in (1e-2, 1e-1):
        out = tmp_path / dry_limit.case_name(target)
        row = dry_limit.run_job(target, {}, cell, str(out), str(out / "row.json"),
                                str(tmp_path / "logs" / f"{target}.log"))
        assert json.loads((out / "row.json").read_text()) == row
        assert (out / "steady.nc").exists() and row["target_I"] == target
        assert all(np.isfinite(row[k]) for k in ("I", "mu", "phi", "wall_time"))
        rows.append(row)
    ds = dry_limit.write_table(rows[::-1], tmp_path / "table.csv", tmp_path / "table.nc")
    assert list(ds["dry_case"].values) == ["I0.01", "I0.1"]  # ordered by target I
    assert ds["mu"].values[1] == rows[1]["mu"]
    assert_documented(ds, "dry table.nc")
    assert (tmp_path / "table.csv").read_text().startswith("dry_case,target_I,I,I_sem,mu")
