"""Fluid through grains that never move (a fixed array, a frozen packing): no DEM, no remap.

The grains are a boundary of the fused fluid step (:func:`simulator.coupling.exchange.
stream_with_grains`), with either grain boundary. What the links add to the fluid's mass,
sum (f_q - f*_j) per grain (zero on resting halfway walls up to round-off, not for the
interpolated boundary), is returned in the next step as the coupled step's mass correction does
(:func:`simulator.coupling.refill.mass_shares`: -mass/n on the rest population of each of the
grain's n link ends), so the fluid's mass stays that of the start, up to the last step's link
mass, for any run length. The force is read as the mean over the last two steps
(:func:`held_forces`), as the coupled step holds it: the interpolated boundary's exchange carries
a small period-2 component that the two-step mean removes (docs/records/square-array.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simulator.coupling.exchange import MovingGrains, fill_solid, stream_with_grains
from simulator.coupling.refill import mass_shares
from simulator.lbm import solver


@dataclass(frozen=True)
class FixedBed:
    """The fluid step without grains, and the grains at rest (their mapping without link
    lists: the fused step finds the links from the owner map); ``previous_lu`` (N, 3): the
    force and torque of the step before the last (lattice units)."""

    fluid: solver.Fluid
    grains: MovingGrains
    previous_lu: np.ndarray

    @classmethod
    def build(cls, fluid: solver.Fluid, ny: int, nx: int, pos_lu, radius_lu, *, gap_lu: float,
              interpolated: bool = False) -> "FixedBed":
        """Map grains of contact radii ``radius_lu`` at ``pos_lu`` (lattice units) on the ny x nx
        lattice of ``fluid`` (whose boundaries hold no grains)."""
        grains = MovingGrains.build(pos_lu, radius_lu, ny, nx, gap_lu=gap_lu,
                                    galilean_invariant=False, links=False,
                                    interpolated=interpolated)
        return cls(fluid=fluid, grains=grains, previous_lu=np.zeros((grains.mapping.n_grains, 3)))


def step(bed: FixedBed, state: solver.FluidState) -> solver.FluidState:
    """One fused fluid step past the grains, giving back the last step's link mass; writes
    ``bed.grains.force_lu``, ``torque_lu``, ``mass_lu`` (the exchange of this step)."""
    g = bed.grains
    bed.previous_lu[:, :2] = g.force_lu
    bed.previous_lu[:, 2] = g.torque_lu
    mass_shares(g.mapping.link_start, g.mass_lu, g.share_lu)
    return stream_with_grains(bed.fluid, state, g)


def held_forces(bed: FixedBed, average: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(force (N, 2), torque (N,)) in lattice units: the mean of the last two steps' exchange,
    or the last one's (``average=False``)."""
    g = bed.grains
    if not average:
        return g.force_lu.copy(), g.torque_lu.copy()
    return (0.5 * (g.force_lu + bed.previous_lu[:, :2]),
            0.5 * (g.torque_lu + bed.previous_lu[:, 2]))


def advance(bed: FixedBed, state: solver.FluidState, n_steps: int, *, check_every: int = 100,
            rho_dev_max: float = 0.1, mach_max: float = 0.3) -> solver.FluidState:
    """``n_steps`` steps with the fluid monitor every ``check_every`` steps and at the end (the
    solid nodes given their equilibrium first, as the stored state is then read)."""
    return solver.monitored(state, n_steps, lambda s: step(bed, s), check_every=check_every,
                            rho_dev_max=rho_dev_max, mach_max=mach_max,
                            tidy=lambda s: fill_solid(s, bed.grains))
