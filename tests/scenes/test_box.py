"""The box scene: validation naming the key, refusals before the run, fluid-only, grains-only
and coupled runs with their outputs, and the ``check`` subcommand."""
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml

from simulator.scenes import box
from simulator.config import ConfigError, from_mapping
from simulator.scenes import load_scene
from simulator.scenes.interface import silent
from simulator.units import StabilityError

SETTLE = dict(nx=32, ny=64, dx=1.25e-4, y="walls", nu=1e-5, tau=0.8, u_max=0.002,
              gravity=[0.0, -0.1], duration=0.05, sample_every=0.01,
              grains=[dict(x=2.0e-3, y=6.0e-3, radius=5e-4, density=2000.0),
                      dict(x=0.5e-3, y=2.0e-3, radius=5e-4, density=2000.0,
                           motion="prescribed", vx=1e-4)])


def config(**changes):
    return from_mapping(box.Config, {**SETTLE, **changes})


def write(tmp_path, **changes):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump({"scene": "box", **SETTLE, **changes}))
    return path


@pytest.mark.parametrize("changes, key", [
    (dict(nxx=3), "nxx"),
    (dict(grains=[dict(x=1e-3, y=1e-3, density=2000.0)]), "radius"),
    (dict(grains=[dict(x=1e-3, y=1e-3, radius=5e-4, density=2000.0, motion="spinning")]),
     "motion"),
    (dict(grains=[dict(x=1e-3, y=2e-4, radius=5e-4, density=2000.0)]), "overlaps a wall"),
    (dict(grains=[dict(x=1e-3, y=2e-3, radius=5e-4, density=2e3),
                  dict(x=1.5e-3, y=2e-3, radius=5e-4, density=2e3)]), "overlap"),
    (dict(gap_lu=0.5), "gap_lu"),
    (dict(tau=None, u_max=None), "tau"),
    (dict(fluid=False, grains=[]), "nothing to simulate"),
    (dict(grains=[dict(x=1e-3, y=2e-3, radius=5e-4, density=2e3, motion="prescribed")]),
     "prescribed grains need at least one free grain"),
    (dict(fluid=False, grains=[dict(x=1e-3, y=2e-3, radius=5e-4, density=2e3, motion="fixed")]),
     "nothing would move"),
    (dict(boundary="curved"), "boundary"),
    (dict(y="periodic", wall_velocity_top=0.1), "wall_velocity"),
])
def test_bad_input_is_refused_naming_the_key(changes, key):
    with pytest.raises(ConfigError) as err:
        config(**changes)
    assert key in str(err.value)


@pytest.mark.parametrize("changes, fix", [
    (dict(tau=0.501), "choose tau in it"),
    (dict(u_max=1.0), "d/dx >="),  # Mach 2 at tau = 0.8: the fix is a finer lattice
    # no u_max, but a prescribed grain at 1 m/s: the scene's own speeds are checked too
    (dict(u_max=None, grains=[SETTLE["grains"][0], dict(x=2e-3, y=1.5e-3, radius=5e-4,
                                                        density=2e3, motion="prescribed",
                                                        vx=1.0)]), "Mach"),
    # Ma 0.076 passes the fluid bound (0.1), not the solid one (units.SOLID_MACH_MAX = 0.05)
    (dict(u_max=None, grains=[SETTLE["grains"][0], dict(x=2e-3, y=1.5e-3, radius=5e-4,
                                                        density=2e3, motion="prescribed",
                                                        vx=0.035)]), "solid Mach"),
])
def test_outside_the_stability_window_is_refused_before_the_run(changes, fix):
    with pytest.raises(StabilityError) as err:
        box.build(config(**changes))
    assert fix in str(err.value)


def test_coupled_run_writes_per_grain_series_with_units(tmp_path, assert_documented,
                                                        assert_cf_compliant):
    cfg = config(snapshot_every=0.05)
    record = box.run(cfg, tmp_path, progress=silent)
    assert record["composition"] == "coupled" and record["n_sub"] >= 1
    ds = xr.open_dataset(tmp_path / "timeseries.nc")
    assert ds.sizes == {"time": 5, "grain": 2}
    for name in box.GRAIN_VARIABLES:
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
    # the free disk settles (the fluid holds it back: slower than free fall g t = 5e-3 m/s)
    vy = ds.vy.values[:, 0]
    assert np.all(vy < 0) and -vy[-1] < 0.5 * 0.1 * 0.05
    assert ds.force_y.values[-1, 0] > 0  # drag points up
    # the prescribed disk moves at its velocity for ever
    np.testing.assert_allclose(ds.vx.values[:, 1], 1e-4)
    np.testing.assert_allclose(ds.x.values[-1, 1] - 0.5e-3, 1e-4 * 0.05, rtol=1e-9)
    snaps = xr.open_dataset(tmp_path / "snapshots.nc")
    assert snaps.ux.shape == (1, 64, 32) and np.isnan(snaps.ux.values).any()
    assert snaps.rho.attrs["units"] == "kg m-3"
    assert_documented(ds, "timeseries.nc")
    assert_documented(snaps, "snapshots.nc")
    assert_cf_compliant(tmp_path / "timeseries.nc")
    assert_cf_compliant(tmp_path / "snapshots.nc")


def test_fluid_only_box_is_the_fluid_step_alone_and_grains_only_is_the_dem_alone(tmp_path):
    """Body-force driven channel (no grains): the mean velocity grows like g t at first; free
    fall of a grain with no fluid: v = g t exactly (velocity Verlet is exact for a constant
    force)."""
    fluid_cfg = config(grains=[], gravity=[0.0, 0.0], body_force=[1e-3, 0.0], duration=0.01,
                       sample_every=0.005)
    b = box.build(fluid_cfg)
    assert b.kind == "fluid"
    box.run(fluid_cfg, tmp_path / "fluid", progress=silent)
    ds = xr.open_dataset(tmp_path / "fluid" / "timeseries.nc")
    # walls at rest brake the flow only within sqrt(nu t) ~ 3e-4 m of a wall (8 mm channel)
    assert ds.fluid_ux_mean.values[0] == pytest.approx(1e-3 * 0.005, rel=0.1)

    dry = config(fluid=False, grains=SETTLE["grains"][:1], duration=0.02, sample_every=0.01)
    b = box.build(dry)
    assert b.kind == "grains" and b.lattice is None
    box.run(dry, tmp_path / "dry", progress=silent)
    ds = xr.open_dataset(tmp_path / "dry" / "timeseries.nc")
    t = ds.time.values
    np.testing.assert_allclose(ds.vy.values[:, 0], -0.1 * t, rtol=1e-9)


def test_check_prints_mapping_margins_and_cost_without_running(tmp_path):
    text = box.check(config())
    for part in ("lattice: 32 x 64", "tau = 0.8000", "margins:", "r_h = 3 lu", "sub-steps",
                 "estimated cost"):
        assert part in text


def run_cli(*argv):
    return subprocess.run([sys.executable, "-m", "simulator", *argv], capture_output=True,
                          text=True, timeout=300)


def test_cli_check_and_run(tmp_path):
    ok = run_cli("check", str(write(tmp_path)))
    assert ok.returncode == 0 and "margins:" in ok.stdout
    bad = run_cli("check", str(write(tmp_path, tau=0.501)))
    assert bad.returncode == 2 and "refused" in bad.stderr and "tau" in bad.stderr
    wall = run_cli("check", str(write(tmp_path, grains=[dict(x=1e-3, y=2e-4, radius=5e-4,
                                                             density=2e3)])))
    assert wall.returncode == 2 and "grains[0] overlaps a wall" in wall.stderr
    out = tmp_path / "out"
    done = run_cli("run", str(write(tmp_path, duration=0.02)), "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert (out / "timeseries.nc").exists() and (out / "run.json").exists()


def test_the_scene_is_registered(tmp_path):
    scene, cfg = load_scene(write(tmp_path))
    assert scene is box.SCENE and isinstance(cfg, box.Config) and len(cfg.grains) == 2


def test_fixed_grains_alone_are_the_fluid_past_them_and_measure_the_permeability(tmp_path):
    """One fixed disk in a periodic box under a body force along x (a square array at solid
    fraction c = 0.1, hydrodynamic diameter ~7.9 nodes, interpolated boundary): no DEM is built,
    the drag balances the body force on the fluid, and the permeability k = nu U / g_x tends to
    the square array's L^2 / K, K = F / (mu U) of Sangani & Acrivos (1982; k from their F = G L^2
    and Darcy's U = k G / mu). Tolerance 3 %: measured 0.7 % below; the interpolated boundary's
    K is within 0.1 % at this resolution (docs/records/square-array.md), and k = nu U / g counts
    the body force on the fluid nodes, which cover the fluid area to about one node in 30."""
    from simulator.studies.square_array import sangani_acrivos
    L, dx, nu, c = 22, 1e-4, 1e-6, 0.1
    r_h = L * np.sqrt(c / np.pi)  # in nodes: c exactly
    dt = 0.5 * dx**2 / (3 * nu)  # tau = 1
    g_lu = 1e-3 * sangani_acrivos(c) * (1 / 6) * (1 - c) / L**2  # U ~ 1e-3: Stokes, low Mach
    scene = dict(nx=L, ny=L, dx=dx, y="periodic", nu=nu, tau=1.0, u_max=1e-3 * dx / dt,
                 body_force=[g_lu * dx / dt**2, 0.0], boundary="interpolated",
                 duration=6000 * dt, sample_every=1000 * dt,
                 grains=[dict(x=L / 2 * dx, y=L / 2 * dx, radius=(r_h + 1.0) * dx,
                              density=2000.0, motion="fixed")])
    cfg = from_mapping(box.Config, scene)
    built = box.build(cfg)
    assert built.kind == "fixed"  # the DEM left out
    assert "DEM: none" in box.check(cfg) and "interpolated" in box.check(cfg)
    record = box.run(cfg, tmp_path, progress=silent)
    assert record["composition"] == "fixed"
    ds = xr.open_dataset(tmp_path / "timeseries.nc")
    assert ds.permeability.attrs["units"] == "m2"
    k = float(ds.permeability.values[-1])
    k_ref = (L * dx) ** 2 / sangani_acrivos(c)
    print(f"k = {k:.5e} m2, L^2/K(Sangani-Acrivos) = {k_ref:.5e} m2")
    assert abs(k / k_ref - 1) < 0.03
    # steady state: the drag balances the body force on the fluid (rho g per fluid node area)
    n_fluid = np.isfinite(box.fluid_fields(box.build(cfg))[0]).sum()
    body = 1000.0 * scene["body_force"][0] * n_fluid * dx**2
    assert float(ds.force_x.values[-1, 0]) == pytest.approx(body, rel=1e-4)
    assert float(ds.vx.values[-1, 0]) == 0.0 and float(ds.x.values[-1, 0]) == L / 2 * dx


def test_the_fixed_array_example_is_a_fixed_bed_that_measures_the_permeability():
    from pathlib import Path
    _, cfg = load_scene(Path(__file__).parents[2] / "config/examples/fixed_array.yaml")
    assert box.build(cfg).kind == "fixed" and box.measures_permeability(cfg)
    assert cfg.boundary == "interpolated"
