"""The stability study: its table on tiny cases, and each instability it met, caught with a
clear message at small size (the guards' own unit tests are listed in
workflow/report/stability.rst and not repeated here)."""
import json
import os
import re
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from simulator import units
from simulator.coupling import step as coupled
from simulator.scenes.shear_cell import plan
from simulator.scenes.shear_cell.settings import KIND_OF
from simulator.studies import stability as st


def by_kind(**settings) -> dict:
    """Settings given by key, as the blocks of a case file (kind -> keys)."""
    out = {}
    for key, value in settings.items():
        out.setdefault(KIND_OF[key], {})[key] = value
    return out


def changed(sc: st.StabilityCase, **settings) -> st.StabilityCase:
    """The stability case with more settings changed (by key)."""
    blocks = {kind: dict(values) for kind, values in sc.settings.items()}
    for kind, values in by_kind(**settings).items():
        blocks.setdefault(kind, {}).update(values)
    return replace(sc, settings=blocks)


#: the smoke cell (gap of one node: gap_d = 1/6 at d/dx = 6; the window's Mach bound)
TINY = {"n_grains": 60, "length_x_d": 8.0, "d_over_dx": 6.0, "gap_d": 1 / 6, "mach_max": 0.1,
        "averaging_strain": 0.5, "transient_strain": 0.1, "ramp_strain": 0.2, "max_strain": 0.8}
#: The smoke cell from the default start (the column stretched to eq. (3)'s Phi).
OK = st.StabilityCase("tiny", "the smoke cell", settings=by_kind(**TINY))
REFUSED = st.StabilityCase("tiny_water", "water at 5.6 s-1 on a coarse lattice",
                           physical=st.WATER_FAST, settings=by_kind(**TINY))


def dense_on_sealed_floor(sc: st.StabilityCase) -> st.StabilityCase:
    """The case from the dry-compacted column (start: compacted) on the sealed floor (drain:
    top, the default), where the trips and the Mach excursion reproduced below were met;
    with the column drained through both faces, drain: both, the rough-top and 0.75-node cells
    stay inside the window (measured: status ok)."""
    return changed(sc, drain="top", start="compacted")


#: eta_f = 10 eta_w at 1.1 s-1, tau ~ 0.6: the rough-top case the density guard stopped
TAU_06 = st.StabilityCase("tiny_tau_0.6", "tau ~ 0.6, solid Mach bound",
                          physical={"eta_f": 0.01, "gamma_dot": 1.1}, settings=by_kind(**TINY))
FLUID_STOP = re.compile(r"fluid instability at step \d+, node \(x=\d+, y=\d+\): (density deviation"
                        r"|Mach number|non-finite).* exceeds the bound")


@pytest.fixture(scope="module")
def tiny_rows(tmp_path_factory):
    root = tmp_path_factory.mktemp("stability")
    return root, [st.run_case(OK, root / "ok"), st.run_case(REFUSED, root / "refused")]


def test_the_case_list_covers_the_issue():
    cases = {c.name: c.case() for c in st.CASES}
    kappas = sorted(c.material.stiffness_ratio for c in cases.values())
    assert kappas[0] == 1e3 and kappas[-1] == 1e6 and {1e4, 1e5} <= set(kappas)
    ph = [c.physical for c in cases.values()]
    assert any(p.eta_f == 2.5 and p.gamma_dot == 0.28 for p in ph)  # 2500 eta_w
    water = [k for k, c in cases.items() if c.physical.eta_f == 1e-3 and c.physical.gamma_dot == 5.6
             and c.physical.sigma_s == 20]
    assert len(water) == 2  # refused at d/dx = 8, run just above the resolution it names
    assert any(p.density_ratio == 0.5 for p in ph)
    assert {20.0, 120.0} <= {p.sigma_s for p in ph}
    e = [c.material.restitution for c in cases.values()]
    assert min(e) <= 0.05 and max(e) >= 0.99


def test_table_rows_of_a_run_and_a_refusal(tiny_rows, tmp_path):
    root, (ok, refused) = tiny_rows
    assert ok["status"] == "ok" and ok["caught_by"] == "" and ok["finite"] == 1
    assert ok["exceeded"] == ""
    assert ok["tau"] >= units.TAU_MIN and ok["n_sub"] >= 1 and ok["strain"] == pytest.approx(0.8, abs=0.03)
    assert abs(ok["mass_drift"]) < 1e-9 and ok["mass_drift_max"] < 1e-9  # restore_mass: round-off
    assert 0 < ok["overlap_max_d"] < 0.05 and 0 < ok["mach_grain_max"] < units.SOLID_MACH_MAX
    assert 0 < ok["mach_fluid_max"] < units.MACH_MAX and 0 < ok["rho_dev_max"] < 0.1
    # The power balance E is the row's own: dissipation over injection from its summary. Its
    # value is not bounded here: over 0.8 strain the cell is not steady, and over five packings
    # (seeds 0-4) E ranged 0.46-1.62 from this start and 0.21-2.10 from the compacted column,
    # so a bound would be a guess; its physics is tested where it is exact
    # (test_energy_balance_is_one_for_a_homogeneous_steady_shear).
    summary = json.loads((root / "ok" / "run.json").read_text())["summary"]
    assert ok["energy_balance"] == st.energy_balance(summary, 1.0) and np.isfinite(ok["energy_balance"])
    assert ok["time_per_strain"] > 0
    # the records come from the run's own files
    record = json.loads((root / "ok" / "run.json").read_text())
    assert record["monitor"]["mach_grain_max"] == ok["mach_grain_max"]
    ts = xr.open_dataset(root / "ok" / "timeseries.nc")
    assert float(ts["overlap_max_d"].max()) == pytest.approx(ok["overlap_max_d"])
    assert ts["mach_fluid_max"].attrs["units"] == "1"
    # refused up front: no step, the bound and the fix in the message, nothing written
    assert refused["status"] == "refused" and "below tau_min" in refused["message"]
    assert "d/dx >=" in refused["message"] and np.isnan(refused["tau"])
    assert sorted(p.name for p in (root / "refused").iterdir()) == ["case.yaml"]
    ds = st.write_table([ok, refused], tmp_path / "table.csv", tmp_path / "table.nc")
    table = pd.read_csv(tmp_path / "table.csv")
    assert list(table["case"]) == ["tiny", "tiny_water"] and list(table["status"]) == ["ok", "refused"]
    back = xr.open_dataset(tmp_path / "table.nc")
    assert back["time_per_strain"].attrs["units"] == "s" and back["tau"].attrs["units"] == "1"
    assert back.attrs["Conventions"] == "CF-1.10" and ds.sizes["case"] == 2


def test_energy_balance_is_one_for_a_homogeneous_steady_shear():
    summary = dict(sigma_t_wall=10.0, sigma_fluid_xy=1.0, sigma_t=9.5, sigma_t_kinetic=0.5,
                   gamma_dot=2.0, gap=0.02, wall_height=0.04)
    # D = (9.5 + 0.5 + 1) * 2 * 0.02, P = (10 + 1) * 1 * 0.04: the same power
    assert st.energy_balance(summary, gamma_dot_imposed=1.0) == pytest.approx(1.0)
    assert st.energy_balance({**summary, "gamma_dot": 1.0}, 1.0) == pytest.approx(0.5)  # slip


def test_rough_top_at_tau_06_without_the_solid_speed_margin_is_stopped_by_the_monitor(
        tmp_path, monkeypatch, without_stress_bound):
    """The instability the study met: planned for the walls' speed only, free grains outrun
    the walls (Ma 0.079 against 0.039 planned here) and the fluid's density leaves the window;
    the monitor stops the run with the step, node and quantity, the records up to the last
    sample go to failure.json, and no result file is written."""
    monkeypatch.setattr(plan, "SOLID_SPEED_MARGIN_D", 0.0)
    row = st.run_case(dense_on_sealed_floor(TAU_06), tmp_path)
    assert row["status"] == "failed" and row["caught_by"] == "fluid monitor"
    assert FLUID_STOP.search(row["message"]) and "Lower the Mach number" in row["message"]
    failure = json.loads((tmp_path / "failure.json").read_text())
    assert failure["error"] == "InstabilityError" and failure["monitor"]["samples"] >= 1
    assert row["mach_grain_max"] > row["mach_solid_planned"] and row["finite"] == 1
    assert not (tmp_path / "steady.nc").exists() and not (tmp_path / "run.json").exists()


def test_the_solid_speed_margin_keeps_the_same_case_in_the_window(tmp_path):
    assert plan.SOLID_SPEED_MARGIN_D == 10.0
    row = st.run_case(TAU_06, tmp_path)
    assert row["status"] == "ok" and row["finite"] == 1 and row["exceeded"] == ""
    assert row["mach_fluid_max"] < units.MACH_MAX and row["rho_dev_max"] < 0.1
    # the walls (h/2 ~ 5 d) planned at a third of the solid bound: room for 10 d of excess
    assert row["mach_solid_planned"] < units.SOLID_MACH_MAX / 2


@pytest.mark.parametrize("name, where", [
    # eta_f = 100 eta_w, 1 s-1, d/dx = 8: the confinement squeezes the fluid out of the one-node
    # gaps until the density leaves the window (measured near the bottom wall, strain 0.65)
    ("sigma_120_gap_1_node", "density deviation"),
    # d/dx = 6 with gap_d = 0.125: 0.75 node between touching grains (strain 0.35)
    ("gap_0.75_node", "density deviation"),
])
def test_squeezed_gaps_are_stopped_by_the_monitor(tmp_path, name, where, without_stress_bound):
    """The study's rows whose gap between touching grains is one node or less: the monitor
    stops them with the step, node and quantity; the records up to the last sample are kept
    and no result file is written. (The default gap_d = 1/7, 1.14 node at d/dx = 8, runs them.)"""
    row = st.run_case(dense_on_sealed_floor(st.BY_NAME[name]), tmp_path)
    assert row["status"] == "failed" and row["caught_by"] == "fluid monitor"
    assert FLUID_STOP.search(row["message"]) and where in row["message"]
    assert 0 < row["strain"] < 1.5 and row["finite"] == 1
    assert not (tmp_path / "steady.nc").exists()


def test_water_near_tau_min_with_a_one_node_gap_and_s_nu_outruns_its_planned_fluid_mach(tmp_path):
    """The study's row water_tau_min_gap_1_node (water at 1.2 s-1, tau = 0.505, d/dx = 8) with
    the energy moments relaxed at s_nu (bulk_rate null), from the dry-compacted column: the
    fluid next to the moving rough top wall runs far faster than the lattice was planned for
    while the grains stay slow; below the guards' limits it runs, and the row names the fluid
    Mach bound exactly when its peak passes it.

    Measured (packings 0-3, two kernels that differ by round-off only): peak fluid Mach
    0.081-0.115 against the planned 0.031, so 2x the plan is a bound with margin. Whether a
    packing passes 0.1 is a matter of its trajectory, not of the rates: packing 0 peaked at
    0.115 and 0.090 with the two kernels (benchmarks/coupled.md, "Solid nodes collided too")."""
    case = dense_on_sealed_floor(changed(st.BY_NAME["water_tau_min_gap_1_node"], bulk_rate=None))
    row = st.run_case(case, tmp_path)
    # the Mach the run's lattice was planned for, from the run's own record
    planned = json.loads((tmp_path / "run.json").read_text())["monitor"]["mach_fluid_planned"]
    assert row["tau"] == pytest.approx(units.TAU_MIN, abs=1e-3)
    assert row["status"] == "ok" and row["finite"] == 1
    assert row["mach_fluid_max"] > 2 * planned
    assert row["exceeded"].startswith("fluid Mach") == (row["mach_fluid_max"] > units.MACH_MAX)
    assert row["mach_grain_max"] < units.SOLID_MACH_MAX


def test_the_default_bulk_rate_keeps_the_same_row_below_the_fluid_mach_bound(tmp_path):
    # Measured: with s_e = s_eps = 1.5 the row's peak fluid Mach is 0.078 and its
    # peak |rho - 1| 0.035, against 0.115 and 0.050 with s_nu: more damping of the energy
    # moments lowers both.
    row = st.run_case(st.BY_NAME["water_tau_min_gap_1_node"], tmp_path)
    assert row["status"] == "ok" and row["finite"] == 1 and row["exceeded"] == ""
    assert row["mach_fluid_max"] < units.MACH_MAX


def test_a_grain_guard_stop_is_a_failed_row(tmp_path, monkeypatch):
    """The grain-speed guard (its physics: tests/coupling/test_step.py, test_light.py) stops a
    shear cell as a failed row with its message; here triggered by lowering the guard."""
    monkeypatch.setattr(coupled.check_grains, "__defaults__", (1e-3,))
    row = st.run_case(OK, tmp_path)
    assert row["status"] == "failed" and row["caught_by"] == "grain-speed guard"
    assert re.search(r"grain \d+ unstable at lattice step \d+: speed .* exceeds the guard",
                     row["message"])
    assert json.loads((tmp_path / "failure.json").read_text())["error"] == "GrainInstabilityError"


def test_bounds_passed_while_running_are_named_not_hidden():
    row = {"mach_fluid_max": 0.113, "mach_grain_max": 0.03, "tau": 0.507}
    assert st.exceeded(row) == f"fluid Mach 0.113 > {units.MACH_MAX:g}"
    assert st.exceeded({"mach_fluid_max": float("nan"), "mach_grain_max": float("nan")}) == ""


def test_a_stability_job_runs_numba_on_the_threads_it_was_given(tmp_path):
    # Snakemake does not limit Numba: left at its default, two jobs on 2 cores ran 4 threads and
    # each case ~20x slower. The job sets the count itself (a refused case: no run needed).
    script = ("import sys, numba\n"
              "from simulator.studies import stability\n"
              "d = sys.argv[1]\n"
              "row = stability.run_job('water_fast_coarse', d + '/out', d + '/row.json', "
              "d + '/log.txt', threads=1)\n"
              "print(row['status'], numba.get_num_threads())\n")
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    proc = subprocess.run([sys.executable, "-c", script, str(tmp_path)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["refused", "1"]
