"""The cost estimates' rates (simulator/scenes/cost.py): the package's rates.json is a full
`bench rates` measurement whose every rate names its command, a bad file is refused with the
remedy, and the coupled rate is interpolated in log(d/dx) between the measured resolutions."""
import json
import math

import pytest

from simulator.scenes import cost


def test_the_shipped_rates_are_a_full_measurement_with_their_commands():
    data = json.loads(cost.RATES_FILE.read_text())
    assert data["benchmark"] == "rates" and data["quick"] is False
    entries = [data["fluid_mlups"], data["coupled_step_fixed_s"], data["particle_steps_per_s"],
               data["interpolated_cost"], *data["coupled_mlups"]]
    for entry in entries:
        assert entry["command"].startswith("python -m simulator bench ")
    rates = cost.load()
    assert len(rates.coupled) >= 2  # two resolutions: the interpolation has a slope
    assert rates.coupled[0][0] == 8.0  # the campaign's d/dx is measured, not extrapolated


def _write(tmp_path, **changes):
    data = json.loads(cost.RATES_FILE.read_text())
    data.update(changes)
    path = tmp_path / "rates.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("changes, words", [
    ({"quick": True}, "quick True"),
    ({"fluid_mlups": {"value": -1.0, "command": "x"}}, "fluid_mlups = -1.0"),
    ({"coupled_mlups": []}, "no resolution"),
    ({"particle_steps_per_s": {}}, "'value'"),
    ({"interpolated_cost": {"value": 0.0, "command": "x"}}, "interpolated_cost = 0.0"),
])
def test_a_bad_rates_file_is_refused_with_the_remedy(tmp_path, changes, words):
    with pytest.raises(ValueError) as err:
        cost.load(_write(tmp_path, **changes))
    assert words in str(err.value) and "bench rates --write" in str(err.value)


def test_the_coupled_rate_is_linear_in_log_d_between_the_measured_points():
    rates = cost.Rates(fluid_mlups=100.0, coupled_fixed_s=1e-4, coupled=((8.0, 40.0), (32.0, 80.0)),
                       interpolated_cost=1.3, particle_steps_per_s=1e7, version="x",
                       measured_utc="x")
    assert cost.coupled_mlups(8.0, rates) == 40.0 and cost.coupled_mlups(32.0, rates) == 80.0
    assert cost.coupled_mlups(16.0, rates) == pytest.approx(60.0)  # log 16 is halfway
    assert cost.coupled_mlups(4.0, rates) == 40.0 and cost.coupled_mlups(64.0, rates) == 80.0


def test_a_coupled_estimate_is_the_fixed_cost_plus_the_nodes_at_the_net_rate():
    r = cost.load()
    nodes, steps, d = 17600, 1000, 8.0
    expected = steps * (r.coupled_fixed_s + nodes / (cost.coupled_mlups(d, r) * 1e6))
    assert math.isclose(cost.lattice_seconds(nodes, steps, coupled=True, d_over_dx=d), expected)
    assert math.isclose(cost.lattice_seconds(nodes, steps, coupled=True, d_over_dx=d,
                                             interpolated=True), expected * r.interpolated_cost)
    assert math.isclose(cost.lattice_seconds(nodes, steps, coupled=False),
                        nodes * steps / (r.fluid_mlups * 1e6))
    assert "bench rates" in cost.rates_text() and r.version in cost.rates_text()
