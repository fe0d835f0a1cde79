"""Light grains: the virtual-mass remedy of explicit coupling (optional; see the findings below).

Virtual mass (Schwarz, Kempe & Froehlich 2015, J. Comput. Phys. 281, 591, "A temporal
discretization scheme to compute the motion of light particles in viscous flows by an immersed
boundary method"). The fluid's reaction to an acceleration a is, to leading order, -m_a a with
m_a = C_a rho_f V (C_a = 1 for a disk in 2D). Seen one step late by an explicit coupling,

    M a_(n+1) = F - m_a a_n        ->  amplification -m_a / M,  unstable once m_a > M

(rho_s/rho_f below ~1 in 2D). Adding C_V m_a a to both sides, the right one explicitly,

    (M + C_V m_a) a_(n+1) = F_hydro + F_contact + F_ext + C_V m_a a_n,

leaves the equation of motion unchanged when a is smooth and turns the amplification into
(C_V m_a - m_a,lattice)/(M + C_V m_a). Here m_a = rho_f pi r_h^2 (the lattice disk); the DEM
integrates the free grains with mass M + C_V m_a (contacts included, as in Schwarz et al.: the
added mass takes part in collisions) and a_n is the grain's mean acceleration over the
previous lattice step (two steps when the force is averaged). Bookkeeping: sum_n M a_n differs
from the impulse received by the bounded term C_V m_a (U_n - U_(n-1)) (counted in transit by
:func:`simulator.coupling.step.momentum_lu`).

Measured (disk R = 8 or 4 lattice units, rho_s/rho_f = 0.5, constant force, 1e4 steps;
tests/coupling/test_light.py):

- with the one-step force at tau = 0.8 it is the remedy: R = 4 diverges after ~300 steps
  without it and runs 1e4 steps with C_V = 1;
- at tau <= 0.55 the instability that dominates is the period-2 one of
  :mod:`simulator.coupling.step`, which virtual mass does not cure (diverges after 100-550
  steps) and the two-step average does; virtual mass *on top of* the average diverged late
  (R = 8, tau = 0.51: 6000-8600 steps for C_V = 0.5 ... 1; C_V = 0.25 held). Hence the default
  is the average alone and C_V = 0.

The added mass the lattice actually shows is larger than rho_f pi r_h^2: fitting the early
acceleration (steps 20-60) gives m_eff / (rho_f pi r_h^2) = 1.46 at tau = 0.51 and 1.9 at
tau = 0.55 (R = 8): the bounce-back surface lies about half a link outside r_h, the periodic
images confine the flow, and the 2D viscous history force grows like (nu t)^(1/2)/R.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from simulator.dem.particles import FREE, Particles
from simulator.units import StabilityError

#: the lowest density ratio rho_s / rho_f the explicit coupling (two-step average, C_V = 0)
#: runs a sheared packing at: 0.1 is stopped by the guards within 3600 lattice steps at
#: 0.01, 0.1 and 0.5 Pa s, 0.15 runs (docs/records/light-grains.md)
DENSITY_RATIO_MIN = 0.15
#: the largest C_V accepted: C_V = 1 destabilised every density ratio tried (0.1-0.4), 0.5 did not
#: above r = 0.1
VIRTUAL_MASS_MAX = 0.5


def added_mass_si(r_h_si, rho_f_si: float, kind: np.ndarray) -> np.ndarray:
    """m_a = rho_f pi r_h^2 (C_a = 1, a disk in 2D) for free grains, 0 for the others [kg m-1]."""
    return np.where(kind == FREE, rho_f_si * math.pi * np.asarray(r_h_si) ** 2, 0.0)


def with_virtual_mass(p: Particles, added_si: np.ndarray) -> Particles:
    """The DEM's view of the grains: free grains carry M + C_V m_a (``added_si`` already holds
    C_V m_a); glued grains keep inv_mass = 0. Inertia is unchanged: a disk has no rotational
    added mass in potential flow."""
    free = p.kind == FREE
    mass = np.where(free, p.mass + added_si, p.mass)
    return replace(p, mass=mass, inv_mass=np.where(free, 1.0 / mass, 0.0))


def refuse_light_grains(density_ratio: float, virtual_mass: float,
                        ratio_key: str = "density_ratio", mass_key: str = "virtual_mass") -> None:
    """StabilityError for grains lighter than :data:`DENSITY_RATIO_MIN` without virtual mass,
    naming the keys, the bound and the remedies; with C_V > 0 the run-time guards decide (the
    remedy is measured to work at some viscosities only)."""
    if density_ratio >= DENSITY_RATIO_MIN or virtual_mass > 0.0:
        return
    raise StabilityError(
        f"key {ratio_key!r} = {density_ratio:g} is below {DENSITY_RATIO_MIN:g}, the lightest "
        "grains the explicit coupling runs (lighter ones are stopped by the guards within a "
        f"few thousand lattice steps; docs/records/light-grains.md): raise {ratio_key}, or set "
        f"{mass_key!r} (virtual mass C_V in (0, {VIRTUAL_MASS_MAX:g}]; C_V = 0.25 ran r = 0.1 at "
        "0.01 and 0.1 Pa s but not at 0.5 Pa s, so the run-time guards decide)")

