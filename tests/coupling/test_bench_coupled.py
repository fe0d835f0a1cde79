"""``bench coupled`` prints the documented JSON keys (no timing is asserted)."""
import json
import subprocess
import sys


def test_bench_coupled_prints_json_with_the_documented_keys():
    out = subprocess.run([sys.executable, "-m", "simulator", "bench", "coupled", "--nx", "64",
                          "--ny", "64", "--reps", "5", "--steps", "2", "--json"],
                         check=True, capture_output=True, text=True, timeout=300).stdout
    result = json.loads(out.strip().splitlines()[-1])
    for key in ("coupled_mlups", "fluid_mlups", "ratio", "n_sub", "grains", "phi_box", "path"):
        assert key in result
    assert result["grains"] > 20 and 0.6 < result["phi_box"] < 0.85 and result["n_sub"] >= 1
    assert result["ratio"] == result["coupled_mlups"] / result["fluid_mlups"] > 0
