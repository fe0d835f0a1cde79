"""The immersed shear cell end to end on a tiny case: outputs, refusals, kill and resume."""
import json
import os
import pickle
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml

from simulator.analysis import layout

TINY = {"scene": "shear_cell",
        "physical": {"eta_f": 0.1, "gamma_dot": 1.0, "sigma_s": 50.0, "density_ratio": 2.5, "group": "test"},
        "numerics": {"n_grains": 60, "length_x_d": 8.0, "d_over_dx": 6.0, "averaging_strain": 0.6,
                     "transient_strain": 0.2, "ramp_strain": 0.2, "excluded_layers": 2,
                     "sample_strain": 0.05, "max_strain": 1.5}}


def write_case(path, **changes):
    data = yaml.safe_load(yaml.safe_dump(TINY))
    for block, values in changes.items():
        data[block].update(values)
    path.write_text(yaml.safe_dump(data))
    return path


def run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "simulator", "run", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=600)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    root = tmp_path_factory.mktemp("shear_cell")
    case = write_case(root / "case.yaml")
    proc = run(case, "--out", root / "out")
    assert proc.returncode == 0, proc.stderr
    return root


def test_outputs_follow_the_data_contract(reference):
    out = reference / "out"
    assert sorted(p.name for p in out.iterdir()) == ["run.json", "steady.nc", "timeseries.nc"]
    ds = xr.open_dataset(out / "steady.nc")
    for name in layout.REQUIRED:
        for suffix in ("", "_std", "_sem"):
            assert np.isfinite(float(ds[name + suffix])), name + suffix
            assert ds[name + suffix].attrs["units"] == layout.QUANTITIES[name][0]
    assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["eta_f"] == 0.1
    # A dense sheared packing: Phi near the paper's range, a positive friction, sigma_n ~ sigma_s.
    assert 0.7 < float(ds["phi"]) < 0.86
    assert 0.05 < float(ds["mu"]) < 0.8
    assert float(ds["sigma_n"]) == pytest.approx(50.0, rel=0.35)
    record = json.loads((out / "run.json").read_text())
    assert record["lbm_steps"] > 0 and record["lattice"]["tau"] >= 0.505
    assert (reference / "out" / "checkpoint.pkl").exists() is False


def steps_checkpointed(path) -> int:
    """Samples in the run's checkpoint so far (0 before the first; written atomically)."""
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh).steps_done
    except FileNotFoundError:
        return 0


def test_killed_run_resumes_to_the_same_result(reference, tmp_path):
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "out"
    env = dict(os.environ, SIMULATOR_CHECKPOINT_EVERY_S="0")
    proc = subprocess.Popen([sys.executable, "-m", "simulator", "run", str(case), "--out", str(out)],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ckpt = out / "checkpoint.pkl"
    deadline = time.time() + 300
    # Kill a few samples in, read from the checkpoint itself rather than guessed from a sleep:
    # the tiny case shears in under a second, so a fixed delay may miss the run or hit its end
    # (a kill at any later point must also resume correctly: tests/test_runner.py covers the
    # kill between the last checkpoint and the results).
    while time.time() < deadline and proc.poll() is None and steps_checkpointed(ckpt) < 3:
        time.sleep(0.01)
    proc.send_signal(signal.SIGSTOP)  # frozen while we decide: it cannot finish meanwhile
    if proc.poll() is not None:
        pytest.fail("the run ended before it could be killed; make the case longer")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (out / "steady.nc").exists()  # a killed run leaves no result that looks complete
    resumed = run(case, "--out", out, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    a = xr.open_dataset(reference / "out" / "timeseries.nc")
    b = xr.open_dataset(out / "timeseries.nc")
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)  # bitwise


@pytest.mark.parametrize("block,values,match", [
    ("physical", {"eta_f": -1e-3}, "eta_f"),
    ("physical", {"sigma_s": 0.0}, "sigma_s"),
    ("numerics", {"n_grainz": 3}, "unknown key 'numerics.n_grainz'"),
    ("numerics", {"bulk_rate": 2.0}, "key 'bulk_rate' must lie in (0, 2)"),
])
def test_broken_case_is_refused_and_writes_nothing(tmp_path, block, values, match):
    case = write_case(tmp_path / "case.yaml", **{block: values})
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 2 and match in proc.stderr
    assert not (tmp_path / "out").exists()


def tiny_cell(**numerics):
    """The TINY case built (no run), with changes to its numerics."""
    from simulator.scenes import shear_cell
    mapping = yaml.safe_load(yaml.safe_dump(TINY))
    mapping.pop("scene")
    mapping["numerics"].update(numerics)
    return shear_cell.build(shear_cell.load(mapping))


def test_a_case_without_the_bulk_rate_key_damps_the_energy_moments_at_1_5():
    """The default since 0.5.0 (tests/coupling/test_undriven_packing.py says why)."""
    rates = tiny_cell().coupling.fluid.relaxation
    assert rates.s_e == rates.s_eps == 1.5 != rates.s_nu


@pytest.mark.parametrize("bulk_rate", [None, 1.5, 1.2])
def test_the_bulk_rate_key_sets_the_energy_moments_rates_of_the_cell(bulk_rate):
    """numerics.bulk_rate reaches the cell's MRT rates s_e = s_eps; null keeps s_nu = 1/tau
    (the rates of version 0.4.0 and earlier)."""
    cell = tiny_cell(bulk_rate=bulk_rate)
    rates = cell.coupling.fluid.relaxation
    expected = rates.s_nu if bulk_rate is None else bulk_rate
    assert rates.s_nu == pytest.approx(1.0 / cell.lattice.tau, rel=1e-12)
    assert rates.s_e == expected and rates.s_eps == expected


def test_case_outside_the_stability_window_is_refused_before_running(tmp_path):
    # Water at 5.6 s-1 on a coarse lattice: tau would fall below tau_min at the Mach bound.
    case = write_case(tmp_path / "case.yaml", physical={"eta_f": 1e-3, "gamma_dot": 5.6})
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 2 and "below tau_min" in proc.stderr and "d/dx >=" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_check_prints_the_plan_or_the_refusal_without_running(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "simulator", "check", str(write_case(tmp_path / "a.yaml"))],
                        capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert "lattice: 48 x" in ok.stdout and "margins:" in ok.stdout and "estimated cost" in ok.stdout
    bad = write_case(tmp_path / "b.yaml", physical={"eta_f": 1e-3, "gamma_dot": 5.6})
    proc = subprocess.run([sys.executable, "-m", "simulator", "check", str(bad)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 2 and "below tau_min" in proc.stderr and "d/dx >=" in proc.stderr


def test_the_papers_literal_drive_does_not_shear_the_grains(tmp_path, reference):
    # With a flat frictionless top wall the fluid alone must carry the shear stress mu sigma_s
    # (~15 Pa here) to the grains, but its viscous stress is only eta_f gamma_dot = 0.1 Pa: the
    # packing rides on the bottom wall (measured gamma_dot ~ -0.005 s-1 against 1 s-1 imposed,
    # mu ~ 0), while the rough top drive shears it (the reference run).
    case = write_case(tmp_path / "case.yaml", numerics={"drive": "fluid_boundary"})
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    literal = xr.open_dataset(tmp_path / "out" / "steady.nc")
    rough = xr.open_dataset(reference / "out" / "steady.nc")
    assert abs(float(literal["gamma_dot"])) < 0.05 * 1.0
    assert abs(float(literal["mu"])) < 0.05
    assert float(rough["gamma_dot"]) > 0.5 and float(rough["mu"]) > 0.1


def test_a_viscous_packing_that_dilates_puts_its_pore_fluid_in_suction(tmp_path):
    # Pore-pressure feedback (shear_cell docstring): at eta_f gamma_dot / sigma_s = 0.02 the
    # sheared packing dilates faster than the fluid can flow in through the bed, so the pore
    # fluid is in suction and the grain skeleton carries sigma_s plus that suction. Measured on
    # this cell (1 strain): suction 1.3 sigma_s on average, sigma_n 2.5 sigma_s, the wall 0.3 d
    # higher; with eta_f = 0.01 Pa s the suction averages 0.0 +- 0.2 sigma_s. Bounds: suction
    # > 0.5 sigma_s, and sigma_n - sigma_s equal to it within a factor 2 (the lift and the
    # fluid's own normal stresses make up the rest), the column rising.
    case = write_case(tmp_path / "case.yaml", physical={"eta_f": 1.0}, numerics={"max_strain": 1.0})
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    ts = xr.open_dataset(tmp_path / "out" / "timeseries.nc")
    shear = ts["strain"].values > 0.2
    suction = -float(np.mean(ts["pore_pressure"].values[shear])) / 50.0
    excess = float(np.mean(ts["sigma_n"].values[shear])) / 50.0 - 1.0
    assert ts["pore_pressure"].attrs["units"] == "Pa"
    assert suction > 0.5
    assert 0.5 < excess / suction < 2.0
    wall = ts["wall_height"].values
    assert wall[-1] > wall[0] + 0.1 * 2.5e-3
