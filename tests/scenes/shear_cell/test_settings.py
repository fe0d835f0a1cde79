"""Case files: settings by kind, validated with the key named, defaults, the key from the
control values alone, and a clear message for a case file of the former flat layout."""
import dataclasses

import pytest

from simulator.config import ConfigError
from simulator.dem.contacts import DEFAULT_KT_RATIO, PairLaw
from simulator.scenes.shear_cell.settings import (KINDS, Case, Drain, Physical, Resolution, Run,
                                                  Setup, case_from_mapping, case_key)


def test_key_depends_on_the_four_control_values_only():
    p = Physical(eta_f=1e-3, gamma_dot=5.6, sigma_s=20, density_ratio=2.5)
    assert case_key(p) == "eta0.001_gd5.6_s20_r2.5"
    assert Case(p, resolution=Resolution(d_over_dx=16)).key == Case(p).key
    assert case_key(Physical(eta_f=2.5, gamma_dot=0.28, sigma_s=120, density_ratio=0.5)) == "eta2.5_gd0.28_s120_r0.5"


def test_round_trip_through_a_mapping_keeps_only_changed_settings():
    case = Case(Physical(eta_f=0.1, group="eta_f"), setup=Setup(seed=3, drain=Drain.BOTH),
                run=Run(max_strain=12.0))
    data = case.to_mapping()
    assert data["scene"] == "shear_cell"
    assert data["setup"] == {"drain": "both", "seed": 3} and data["run"] == {"max_strain": 12.0}
    assert "material" not in data and "resolution" not in data
    data.pop("scene")
    assert case_from_mapping(data) == case


def test_every_setting_becomes_one_attribute_with_a_plain_value():
    attrs = Case(Physical()).settings_attrs()
    n_fields = sum(len(dataclasses.fields(cls)) for cls in KINDS.values())
    assert len(attrs) == n_fields
    assert attrs["setup_drive"] == "rough_top" and attrs["material_zeta_t"] == "null"
    assert attrs["resolution_gap_d"] == pytest.approx(1 / 7)


def test_the_material_defaults_are_the_contact_law_defaults():
    # the shear cell passes every material field to the pair law; its defaults must be the law's
    law = PairLaw(1.0)
    m = KINDS["material"]()
    assert (m.restitution, m.mu_s, m.zeta_t, m.kt_ratio) == (law.restitution, law.mu_s, law.zeta_t,
                                                             law.kt_ratio) == (0.5, 0.4, None,
                                                                               DEFAULT_KT_RATIO)


@pytest.mark.parametrize("data,match", [
    ({"physical": {"eta_f": -1e-3}}, "eta_f"),
    ({"physical": {"sigma_s": 0}}, "sigma_s"),
    ({"physical": {"viscosity": 1}}, "unknown key 'physical.viscosity'"),
    ({"physical": {}, "material": {"restitution": 1.5}}, "restitution"),
    ({"physical": {}, "resolution": {"tau_min": 0.5}}, "tau_min"),
    ({"physical": {}, "resolution": {"gap_d": 0.05}}, "gap_d"),
    ({"physical": {}, "setup": {"drain": "bottom"}}, r"key 'setup.drain' = 'bottom' must be one of \['top', 'both'\]"),
    ({"physical": {}, "setup": {"start": "dilated"}}, "key 'setup.start' = 'dilated' must be one of"),
    ({"physical": {}, "setup": {"start_phi_c": 1.2}}, "key 'setup.start_phi_c' must lie in"),
    ({"physical": {}, "run": {"max_strain": 2.0}}, "max_strain"),
    ({"physical": {}, "run": {"gap_d": 0.2}}, "unknown key 'run.gap_d'"),
    ({"physical": {}, "extra": 1}, "unknown key 'extra'"),
    ({"setup": {}}, "missing key 'physical'"),
])
def test_broken_values_are_refused_naming_the_key(data, match):
    with pytest.raises(ConfigError, match=match):
        case_from_mapping(data)


def test_a_case_file_of_the_former_flat_layout_is_told_where_each_key_went():
    with pytest.raises(ConfigError) as err:
        case_from_mapping({"physical": {}, "numerics": {"gap_d": 0.25, "n_grains": 60, "mu_s": 0.3}})
    message = str(err.value)
    assert "numerics.gap_d -> resolution.gap_d" in message
    assert "numerics.n_grains -> setup.n_grains" in message
    assert "numerics.mu_s -> material.mu_s" in message
