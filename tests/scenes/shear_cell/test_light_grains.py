"""Grains lighter than the explicit coupling runs are refused up front, and the bound is real:
below it a sheared packing is stopped by the guards within a few dozen steps, at it the same
cell runs (docs/records/light-grains.md has the sweep behind DENSITY_RATIO_MIN)."""
import pytest

from simulator.coupling.light import DENSITY_RATIO_MIN, VIRTUAL_MASS_MAX
from simulator.coupling.step import GUARD_ERRORS
from simulator.scenes import shear_cell
from simulator.scenes.interface import silent
from simulator.scenes.shear_cell.settings import case_from_mapping
from simulator.units import StabilityError

from .tiny import tiny_mapping

# the sweep's fastest instability: 0.01 Pa s at 2.2 s-1 (tau 0.53), r = 0.1 stopped at step 46
FLUID = {"eta_f": 0.01, "gamma_dot": 2.2}
SHORT = {"d_over_dx": 8.0, "mach_max": 0.03, "max_strain": 1.5, "transient_strain": 0.2,
         "averaging_strain": 0.6}


def case(r, virtual_mass=0.0, **settings):
    data = tiny_mapping({**FLUID, "density_ratio": r},
                        **{**SHORT, "virtual_mass": virtual_mass, **settings})
    data.pop("scene")
    return case_from_mapping(data)


def test_grains_below_the_bound_are_refused_by_check_and_run_naming_the_remedy(tmp_path):
    light = case(0.1)
    for attempt in (lambda: shear_cell.check(light), lambda: shear_cell.run(light, tmp_path, progress=silent)):
        with pytest.raises(StabilityError, match=r"'physical.density_ratio' = 0.1 is below 0.15") as err:
            attempt()
        assert "resolution.virtual_mass" in str(err.value)
    assert "lattice" in shear_cell.check(case(0.1, virtual_mass=0.25))  # the remedy lifts it
    assert "lattice" in shear_cell.check(case(DENSITY_RATIO_MIN))
    with pytest.raises(ValueError, match="virtual_mass"):
        case(0.1, virtual_mass=2 * VIRTUAL_MASS_MAX)


def test_below_the_bound_the_coupling_is_unstable_and_at_it_the_cell_runs(tmp_path):
    # C_V = 1e-12 passes the refusal and changes nothing the guards see: the explicit coupling
    # alone at r = 0.1 (the sweep: stopped at lattice step 46)
    with pytest.raises(GUARD_ERRORS, match=r"step \d+"):
        shear_cell.run(case(0.1, virtual_mass=1e-12), tmp_path / "light", progress=silent)
    # at the bound the same cell runs to its end (0.8 strain), some 70 times as many steps
    record = shear_cell.run(case(DENSITY_RATIO_MIN, max_strain=1.0, averaging_strain=0.4),
                            tmp_path / "bound", progress=silent)
    assert record["lbm_steps"] > 20 * 46 and (tmp_path / "bound" / "steady.nc").exists()
