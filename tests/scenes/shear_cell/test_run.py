"""The immersed shear cell end to end on a tiny case: outputs, refusals, pictures (kill and
resume: test_interruption.py)."""
import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from simulator.analysis import layout
from simulator.dem import contacts as ct
from simulator.dem.particles import BOTTOM
from simulator.diagnostics import packing
from simulator.lbm import fields
from simulator.lbm.lattice import EX
from simulator.diagnostics import granular
from simulator.scenes.shear_cell import plan
from simulator.scenes.shear_cell.settings import case_from_mapping

from .tiny import run, tiny_mapping, write_case

def test_outputs_follow_the_data_contract(reference):
    out = reference / "out"
    assert sorted(p.name for p in out.iterdir()) == ["run.json", "snapshot.nc", "steady.nc",
                                                     "timeseries.nc"]
    ds = xr.open_dataset(out / "steady.nc")
    for name in layout.REQUIRED:
        for suffix in ("", "_std", "_sem"):
            assert np.isfinite(float(ds[name + suffix])), name + suffix
            assert ds[name + suffix].attrs["units"] == layout.QUANTITIES[name][0]
    assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["eta_f"] == 0.1
    # The tiny cell over five packings (seeds 0-4): mu 0.325 +- 0.017, Phi 0.798 +- 0.014,
    # sigma_n / sigma_s 1.13 +- 0.10 (mean +- std). Bounds: mean +- 4 std, which a packing leaves
    # with a chance of ~1e-4 if the values are normal; a change of the physics by more fails.
    assert 0.798 - 4 * 0.014 < float(ds["phi"]) < 0.798 + 4 * 0.014
    assert 0.325 - 4 * 0.017 < float(ds["mu"]) < 0.325 + 4 * 0.017
    assert 1.13 - 4 * 0.10 < float(ds["sigma_n"]) / 50.0 < 1.13 + 4 * 0.10
    record = json.loads((out / "run.json").read_text())
    assert record["lbm_steps"] > 0 and record["lattice"]["tau"] >= 0.505
    assert (reference / "out" / "checkpoint.pkl").exists() is False


@pytest.mark.parametrize("physical,settings,match", [
    ({"eta_f": -1e-3}, {}, "eta_f"),
    ({"sigma_s": 0.0}, {}, "sigma_s"),
    ({}, {"n_grainz": 3}, "unknown key 'setup.n_grainz'"),
    ({}, {"bulk_rate": 2.0}, "key 'resolution.bulk_rate' must lie in (0, 2)"),
])
def test_broken_case_is_refused_and_writes_nothing(tmp_path, physical, settings, match):
    case = write_case(tmp_path / "case.yaml", physical, **settings)
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 2 and match in proc.stderr
    assert not (tmp_path / "out").exists()


def tiny_case(**settings):
    mapping = tiny_mapping(**settings)
    mapping.pop("scene")
    return case_from_mapping(mapping)


def tiny_cell(**settings):
    """The TINY case built (no run), with changes to its settings."""
    return plan.build(tiny_case(**settings))


def test_a_case_without_the_bulk_rate_key_damps_the_energy_moments_at_1_5():
    """The default (tests/coupling/test_undriven_packing.py says why)."""
    rates = tiny_cell().coupling.fluid.relaxation
    assert rates.s_e == rates.s_eps == 1.5 != rates.s_nu


@pytest.mark.parametrize("bulk_rate", [None, 1.5, 1.2])
def test_the_bulk_rate_key_sets_the_energy_moments_rates_of_the_cell(bulk_rate):
    """resolution.bulk_rate reaches the cell's MRT rates s_e = s_eps; null keeps s_nu = 1/tau
    (a plain MRT with the magic parameter)."""
    cell = tiny_cell(bulk_rate=bulk_rate)
    rates = cell.coupling.fluid.relaxation
    expected = rates.s_nu if bulk_rate is None else bulk_rate
    assert rates.s_nu == pytest.approx(1.0 / cell.lattice.tau, rel=1e-12)
    assert rates.s_e == expected and rates.s_eps == expected


def test_case_outside_the_stability_window_is_refused_before_running(tmp_path):
    # Water at 5.6 s-1 on a coarse lattice: tau would fall below tau_min at the Mach bound.
    case = write_case(tmp_path / "case.yaml", {"eta_f": 1e-3, "gamma_dot": 5.6})
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 2 and "below tau_min" in proc.stderr and "d/dx >=" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_check_prints_the_plan_or_the_refusal_without_running(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "simulator", "check", str(write_case(tmp_path / "a.yaml"))],
                        capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert "lattice: 48 x" in ok.stdout and "margins:" in ok.stdout and "estimated cost" in ok.stdout
    bad = write_case(tmp_path / "b.yaml", {"eta_f": 1e-3, "gamma_dot": 5.6})
    proc = subprocess.run([sys.executable, "-m", "simulator", "check", str(bad)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 2 and "below tau_min" in proc.stderr and "d/dx >=" in proc.stderr


def test_the_papers_literal_drive_does_not_shear_the_grains(tmp_path, reference):
    # With a flat frictionless top wall the fluid alone must carry the shear stress mu sigma_s
    # (~15 Pa here) to the grains, but its viscous stress is only eta_f gamma_dot = 0.1 Pa: the
    # packing rides on the bottom wall (measured gamma_dot ~ -0.005 s-1 against 1 s-1 imposed,
    # mu ~ 0), while the rough top drive shears it (the reference run).
    case = write_case(tmp_path / "case.yaml", drive="fluid_boundary")
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    literal = xr.open_dataset(tmp_path / "out" / "steady.nc")
    rough = xr.open_dataset(reference / "out" / "steady.nc")
    assert abs(float(literal["gamma_dot"])) < 0.05 * 1.0
    assert abs(float(literal["mu"])) < 0.05
    assert float(rough["gamma_dot"]) > 0.5 and float(rough["mu"]) > 0.1


def viscous_run(root, **settings):
    """The tiny cell at eta_f = 1 Pa s (eta_f gamma_dot / sigma_s = 0.02), one strain, from the
    dense dry-compacted column (start: compacted), whose dilation must draw in its fluid."""
    case = write_case(root / "case.yaml", {"eta_f": 1.0},
                      **{"max_strain": 1.0, "start": "compacted", **settings})
    proc = run(case, "--out", root / "out")
    assert proc.returncode == 0, proc.stderr
    return xr.open_dataset(root / "out" / "timeseries.nc")


@pytest.fixture(scope="module")
def viscous_top(tmp_path_factory):
    return viscous_run(tmp_path_factory.mktemp("viscous_top"))


def test_a_viscous_packing_that_dilates_puts_its_pore_fluid_in_suction(viscous_top):
    # Pore-pressure feedback (shear_cell.boundaries): at eta_f gamma_dot / sigma_s = 0.02 the
    # sheared packing dilates faster than the fluid can flow in through the bed, so the pore
    # fluid is in suction and the grain skeleton carries sigma_s plus that suction. Measured on
    # this cell (1 strain): suction 1.3 sigma_s on average, sigma_n 2.5 sigma_s, the wall 0.3 d
    # higher; with eta_f = 0.01 Pa s the suction averages 0.0 +- 0.2 sigma_s. Bounds: suction
    # > 0.5 sigma_s, and sigma_n - sigma_s equal to it within a factor 2 (the lift and the
    # fluid's own normal stresses make up the rest), the column rising.
    ts = viscous_top
    shear = ts["strain"].values > 0.2
    suction = -float(np.mean(ts["pore_pressure"].values[shear])) / 50.0
    excess = float(np.mean(ts["sigma_n"].values[shear])) / 50.0 - 1.0
    assert ts["pore_pressure"].attrs["units"] == "Pa"
    assert suction > 0.5
    assert 0.5 < excess / suction < 2.0
    wall = ts["wall_height"].values
    assert wall[-1] > wall[0] + 0.1 * 2.5e-3


def test_drain_both_stands_the_column_on_a_clear_layer_sheared_like_the_rest():
    """drain: both lifts the column by the clear height above it (estimated before compaction),
    adds those rows to the lattice and keeps the imposed Couette profile: the glued bottom
    grains move at -gamma_dot h/2 about the column's mid-height, as with drain: top."""
    top, both = tiny_cell(), tiny_cell(drain="both")
    assert top.floor is None and top.drive.y_floor_si == 0.0
    floor = both.drive.y_floor_si
    d = 2.5e-3
    assert both.floor is not None and floor > 0.5 * d
    p = both.state.dem.particles
    glued = p.kind == BOTTOM
    assert np.min(p.pos[glued, 1] - p.radius[glued]) == pytest.approx(floor, abs=1e-12)
    column = float(both.state.dem.wall.y) - floor
    assert both.drive.y_ref_si == pytest.approx(floor + 0.5 * column, rel=1e-12)
    assert both.drive.velocity(1.0, floor) == pytest.approx(-1.0 * 0.5 * column, rel=1e-12)
    dx = d / 6.0
    assert both.floor.n_rows == int(floor / dx) and both.shape[0] - top.shape[0] >= both.floor.n_rows - 2


def test_the_drained_floor_moves_mass_between_the_clear_layers_and_conserves_it():
    """refill brings the layer below the column and the clear fluid above it to their common
    mean density, taking the mass from above (the box's fluid volume is fixed), and keeps each
    node's velocity: total mass to round-off, velocities to 1e-12."""
    cell = tiny_cell(drain="both")
    s, nx = cell.state, cell.state.fluid.nx
    f = s.fluid.f
    n = cell.floor.n_rows
    f[:, 1:1 + n, 1:nx + 1] *= 0.97  # a layer in suction, as a dilating bed leaves it
    f[:, 1:1 + n, 1:nx + 1] += 1e-3 * fields.equilibrium(np.ones((n, nx)), np.full((n, nx), 0.01),
                                                         np.zeros((n, nx)))
    interior = f[:, 1:-1, 1:nx + 1]

    def velocity(a):
        rho = a.sum(axis=0)
        return (a * EX[:, None, None]).sum(axis=0) / rho

    u0, mass0 = velocity(interior), float(interior.sum())
    clear_from = float(s.dem.wall.y) + 2.5e-3
    moved = cell.floor.refill(s, clear_from, cell.coupling.units.dx_si)
    interior = f[:, 1:-1, 1:nx + 1]
    assert float(interior.sum()) == pytest.approx(mass0, rel=1e-13)
    assert moved > 0
    y = (np.arange(interior.shape[1]) + 0.5) * cell.coupling.units.dx_si
    rho = interior.sum(axis=0)
    assert rho[:n].mean() == pytest.approx(rho[y > clear_from].mean(), rel=1e-13)
    np.testing.assert_allclose(velocity(interior), u0, rtol=0, atol=1e-12)


def test_a_drained_floor_lets_the_viscous_packing_dilate_faster(tmp_path, viscous_top):
    """Fluid through both faces of the column (drain: both): the same suction drives the
    Darcy flow over half the path, so the bed takes its fluid in faster and dilates faster.
    At equal suction the flux would be 4x (path squared); the suction falls as the bed
    dilates, so less: measured on this cell over 1 strain, the wall rose 0.50 d against 0.235 d
    (2.1x) at mean suctions of 1.17 and 1.30 sigma_s. Bound: 1.5x, and the total fluid mass
    conserved (the mass is moved from the clear fluid above, never added)."""
    both = viscous_run(tmp_path, drain="both")
    rise = {name: float(ts["wall_height"].values[-1] - ts["wall_height"].values[0])
            for name, ts in (("top", viscous_top), ("both", both))}
    assert rise["both"] > 1.5 * rise["top"] > 0
    assert float(both["floor_inflow"].values[-1]) > 0
    assert np.all(viscous_top["floor_inflow"].values == 0.0)
    record = json.loads((tmp_path / "out" / "run.json").read_text())
    assert abs(record["monitor"]["mass_drift_max"]) < 1e-10


def test_start_eq3_predicts_phi_from_the_imposed_numbers():
    """start_phi is eq. (3) at Im_0 = (I_0^2 + alpha_v Iv_0)^(1/2) of the imposed values, worked
    by hand for the TINY case (0.1 Pa s, 1 s-1, 50 Pa, r = 2.5, d = 2.5 mm): I_0 = 2.5e-3
    (2500 / 50)^(1/2) = 0.017678, Iv_0 = 0.002, Im_0^2 = 3.125e-4 + 1.18 x 0.002 = 2.6725e-3."""
    assert plan.start_phi(tiny_case(start="compacted")) is None
    expected = 0.8137 / (1.0 + 0.40 * 2.6725e-3 ** 0.5)
    assert plan.start_phi(tiny_case()) == pytest.approx(expected, rel=1e-4)  # eq3, the default


def test_start_eq3_stretches_the_compacted_column_to_the_predicted_phi():
    """The column is stretched, not compacted again: the control volume holds the target Phi
    (within 0.002: stretch_column stops within 1e-3 relative), the grains sit at rest, no two
    overlap more than before, and the lattice grows with the column. Target 0.70 (start_a =
    3.1), well below the compacted ~0.8, so that the stretch is large."""
    compacted = tiny_cell(start="compacted")
    cell = tiny_cell(start="eq3", start_a=3.1)
    target = plan.start_phi(cell.case)
    assert 0.69 < target < 0.71
    cv = granular.control_volume(cell.state.dem, 2.5e-3, cell.case.run.excluded_layers)
    p = cell.state.dem.particles
    assert packing.packing_fraction(p, cv) == pytest.approx(target, abs=0.002)
    assert float(np.abs(p.vel[p.free]).max()) == 0.0
    assert cell.state.dem.wall.y > compacted.state.dem.wall.y + 0.5 * 2.5e-3
    assert cell.shape[0] > compacted.shape[0]

    def deepest(s):
        c = ct.contact_list(s.dem.particles, s.dem.neighbours, s.dem.law, s.dem.length_x)
        return float(c.overlap.max()) if c.overlap.size else 0.0
    assert deepest(cell.state) <= deepest(compacted.state) + 1e-15


def test_two_starts_of_one_packing_end_near_the_same_state(tmp_path):
    """The start state is an input, and the shear forgets it: the same packing stretched to
    eq. (3)'s Phi with the default constants (Phi_0 ~ 0.797) and with a much looser start
    (start_a 3.1: Phi_0 ~ 0.70) ends, after 1.5 strains at 0.1 Pa s, with Phi apart by less
    than half the starts' difference (measured over packings 0-4: 0.02-0.39 of it). What the
    loose start still remembers is its load: it is compacting, the pore fluid expelled from
    the bed carries part of sigma_s (sigma_n 0.28-0.49 sigma_s against 0.96-1.20), and the
    steady test says so (steady = 0)."""
    ends = {}
    for name, settings in (("default", {}), ("loose", {"start_a": 3.1})):
        case = write_case(tmp_path / f"{name}.yaml", **settings)
        proc = run(case, "--out", tmp_path / name)
        assert proc.returncode == 0, proc.stderr
        ends[name] = xr.open_dataset(tmp_path / name / "steady.nc")
    start = {k: float(d["phi_start"]) for k, d in ends.items()}
    end = {k: float(d["phi"]) for k, d in ends.items()}
    assert start["default"] - start["loose"] > 0.08  # the two starts are far apart ...
    assert abs(end["default"] - end["loose"]) < 0.5 * (start["default"] - start["loose"])  # ... the ends not
    assert float(ends["loose"]["sigma_n"]) / 50.0 < 0.8 and int(ends["loose"]["steady"]) == 0
    assert float(ends["default"]["sigma_n"]) / 50.0 > 0.8


def test_a_cases_files_follow_the_output_contract_and_cf(reference, assert_documented,
                                                          assert_cf_compliant):
    for name in ("steady.nc", "timeseries.nc", "snapshot.nc"):
        with xr.open_dataset(reference / "out" / name) as ds:
            assert_documented(ds, name)
            assert ds.attrs["references"].endswith("10.1103/PhysRevE.96.012901")
        assert_cf_compliant(reference / "out" / name)
    with xr.open_dataset(reference / "out" / "steady.nc") as ds:
        assert ds["phi"].attrs["ancillary_variables"] == "phi_std phi_sem"
        assert ds["steady"].attrs["flag_meanings"] == "not_steady steady"
        assert ds["time"].attrs["long_name"].startswith("middle of the averaging window")


def test_snapshots_along_the_run_make_a_picture_and_a_movie(tmp_path):
    """run.snapshot_strain writes snapshots/strain_<k>.nc every that many strains; the final
    state is snapshot.nc, whose grains are the run's own and whose picture the workflow draws;
    python -m simulator movie animates the snapshots."""
    from simulator.analysis import pictures

    case = write_case(tmp_path / "case.yaml", snapshot_strain=0.5)
    proc = run(case, "--out", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    frames = sorted((tmp_path / "out" / "snapshots").glob("strain_*.nc"))
    assert [f.name for f in frames] == ["strain_0001.nc", "strain_0002.nc", "strain_0003.nc"]
    with xr.open_dataset(frames[1]) as snap:
        assert snap.attrs["strain"] == pytest.approx(1.0, abs=0.05)
        assert snap.sizes["grain"] > 60 and snap.sizes["contact"] > 0
        assert np.isnan(snap["fluid_ux"].values).any() and np.isfinite(snap["fluid_ux"].values).any()
    with xr.open_dataset(tmp_path / "out" / "snapshot.nc") as final:
        assert final.attrs["strain"] == pytest.approx(1.5, abs=0.05)
    png = pictures.picture(tmp_path / "out" / "snapshot.nc", tmp_path / "snapshot.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    movie = subprocess.run([sys.executable, "-m", "simulator", "movie", str(tmp_path / "out")],
                           capture_output=True, text=True, timeout=300)
    assert movie.returncode == 0, movie.stderr
    assert (tmp_path / "out" / "movie.gif").read_bytes()[:6] == b"GIF89a"
