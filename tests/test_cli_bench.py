"""The benchmark entry point prints the documented JSON keys (no timing is asserted)."""
import json
import subprocess
import sys

import pytest


def test_bench_lbm_prints_json_with_the_documented_keys():
    out = subprocess.run([sys.executable, "-m", "simulator", "bench", "lbm", "--nx", "32", "--ny", "24",
                          "--reps", "5", "--seconds", "0.01", "--json"],
                         check=True, capture_output=True, text=True).stdout
    result = json.loads(out.strip().splitlines()[-1])
    for key in ("mlups", "threads", "nx", "ny", "triad_gbs", "roofline_mlups", "kernel_mlups"):
        assert key in result
    assert result["nx"] == 32 and result["ny"] == 24 and result["threads"] == 1
    assert result["mlups"] > 0 and result["triad_gbs"] > 0


def test_bench_lbm_refuses_too_few_repetitions():
    proc = subprocess.run([sys.executable, "-m", "simulator", "bench", "lbm", "--reps", "2"],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and "at least 5" in proc.stderr


def test_bench_rates_writes_each_rate_with_its_command_and_the_net_coupled_rate(tmp_path):
    out = tmp_path / "rates.json"
    subprocess.run([sys.executable, "-m", "simulator", "bench", "rates", "--quick", "--rounds",
                    "1", "--write", str(out), "--json"], check=True, capture_output=True, text=True)
    data = json.loads(out.read_text())
    assert data["quick"] is True  # what check refuses: these are not a machine's rates
    assert len(data["rounds"]) == 1
    fixed = data["coupled_step_fixed_s"]["value"]
    assert fixed > 0
    for point in data["coupled_mlups"]:
        assert point["command"].startswith("python -m simulator bench coupled ")
        # the net rate: the step less the small scene's fixed cost, per node
        assert point["mlups"] == pytest.approx(point["nodes"] / (point["step_s"] - fixed) / 1e6)
    assert [p["d_over_dx"] for p in data["coupled_mlups"]] == [8.0, 12.0]
    assert data["fluid_mlups"]["value"] > 0 and data["particle_steps_per_s"]["value"] > 0
    assert data["interpolated_cost"]["value"] > 0
    assert "--boundary both" in data["interpolated_cost"]["command"]
