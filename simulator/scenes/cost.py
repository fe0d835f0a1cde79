"""Update rates for the cost estimates of ``python -m simulator check``, in one place.

Rates on one core of the development machine: the fluid step alone (``python -m simulator
bench lbm``, benchmarks/README.md: ~240 MLUPS at 1024^2), the coupled step at the campaign's
packing (Phi ~ 0.8, d/dx = 8, ``bench coupled``, benchmarks/coupled.md: ~40-50 MLUPS on a quiet
core; dilute boxes are faster, so this over-estimates them) and the DEM (``bench dem``,
benchmarks/dem.md: ~3e7 grain-steps/s). An estimate is an order of magnitude: the machines are
shared and a slow day runs at a third of these rates.
"""
from __future__ import annotations

FLUID_MLUPS = 240.0
COUPLED_MLUPS = 40.0  # DEM sub-steps included
PARTICLE_STEPS_PER_S = 3e7
#: fixed cost of one coupled step (Python and kernel calls; measured ~6e-5 s for one disk on 32^2)
COUPLED_STEP_S = 6e-5


def lattice_seconds(nodes: int, steps: int, coupled: bool) -> float:
    """Estimated one-core seconds of ``steps`` lattice steps on ``nodes`` nodes."""
    if coupled:
        return nodes * steps / (COUPLED_MLUPS * 1e6) + COUPLED_STEP_S * steps
    return nodes * steps / (FLUID_MLUPS * 1e6)


def dem_seconds(grains: int, steps: int) -> float:
    """Estimated one-core seconds of ``steps`` DEM steps of ``grains`` grains."""
    return grains * steps / PARTICLE_STEPS_PER_S


def rates_text() -> str:
    """The rates an estimate used, for the line that prints it."""
    return (f"fluid {FLUID_MLUPS:g}, coupled {COUPLED_MLUPS:g} MLUPS, DEM "
            f"{PARTICLE_STEPS_PER_S:.0e} grain-steps/s; the coupled rate includes the DEM sub-steps")
