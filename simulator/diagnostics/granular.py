"""The granular measurements of one snapshot of a sheared packing, shared by every shear scene.

In the control volume (the band between the walls less ``layers`` grain layers on each side,
:func:`control_volume`): the packing fraction, the contact and kinetic stresses and
mu = sigma_t / sigma_n (Appendix B), the grain velocity profile and its linear fit (gamma_dot,
R2), the inertial number from the measured gamma_dot and sigma_n, the fabric and force
anisotropies with the right-hand side of eq. (8) / (B5), and the coordination numbers.
"""
from __future__ import annotations

import numpy as np

from simulator import rheology
from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.dem.integrate import DEMSystem
from simulator.diagnostics import fabric, packing, profile, stress

#: name -> (units, long_name) of the quantities :func:`sample` returns
QUANTITIES = {
    "phi": ("1", "packing fraction in the control volume"),
    "mu": ("1", "bulk friction coefficient sigma_t/sigma_n from the granular stress"),
    "sigma_t": ("Pa", "granular shear stress (contacts)"),
    "sigma_n": ("Pa", "granular normal stress (contacts)"),
    "sigma_t_kinetic": ("Pa", "kinetic shear stress of the grain velocity fluctuations"),
    "sigma_n_kinetic": ("Pa", "kinetic normal stress of the grain velocity fluctuations"),
    "sigma_t_wall": ("Pa", "shear stress transmitted to the top wall"),
    "sigma_n_wall": ("Pa", "normal stress of the grains on the top wall"),
    "q_over_p": ("1", "stress deviator over mean pressure q/p of the contact stress"),
    "gamma_dot": ("s-1", "shear rate from the grain velocity profile"),
    "profile_r2": ("1", "R2 of the linear fit of the grain velocity profile"),
    "I": ("1", "inertial number"),
    "a_c": ("1", "fabric anisotropy"),
    "a_n": ("1", "normal force anisotropy"),
    "a_t": ("1", "tangential force anisotropy"),
    "theta_c": ("rad", "fabric principal direction"),
    "theta_n": ("rad", "normal force principal direction"),
    "theta_t": ("rad", "tangential force principal direction"),
    "mu_b5": ("1", "(a_c + a_n + a_t)/2, the right-hand side of eq. B5"),
    "Z": ("1", "coordination number"),
    "Z_no_rattlers": ("1", "coordination number without rattlers"),
    "rattler_fraction": ("1", "fraction of rattlers among the grains of the control volume"),
    "gap": ("m", "distance between the wall surfaces"),
    "cv_height": ("m", "height of the control volume"),
}


def wall_surfaces(s: DEMSystem) -> tuple[float, float]:
    """(top of the bottom wall grains, bottom of the top wall) [m]: the glued top grains' lower
    edge for a rough top wall, the wall line itself for a flat one."""
    return packing.wall_surfaces(s.particles, s.wall.y, rough_top=s.wall.mode == wl.MODE_ROUGH)


def control_volume(s: DEMSystem, d_mean: float, layers: int) -> packing.ControlVolume:
    """The control volume of a shear cell: between the wall surfaces less ``layers`` mean
    diameters on each side (refused, naming the fix, where that leaves no band)."""
    y_b, y_t = wall_surfaces(s)
    return packing.control_volume(y_b, y_t, d_mean, s.length_x, layers)


def sample(s: DEMSystem, d_mean: float, rho_s: float, layers: int,
           contacts: ct.ContactSet | None = None) -> dict:
    """All granular diagnostics of one snapshot (names of DATA.md where they exist).

    ``contacts``: the snapshot's contact list, if the caller has it already."""
    p = s.particles
    y_b, y_t = wall_surfaces(s)
    cv = packing.control_volume(y_b, y_t, d_mean, s.length_x, layers)
    c = ct.contact_list(p, s.neighbours, s.law, s.length_x) if contacts is None else contacts
    yc, u = profile.velocity_profile(p, profile.slice_edges(cv, d_mean))
    gdot, u0, r2 = profile.fit_shear_rate(yc, u)
    sig = stress.contact_stress(c, p, cv)
    sig_k = stress.kinetic_stress(p, cv, gdot, u0)
    st, sn, mu = stress.shear_normal(sig)
    stk, snk, _ = stress.shear_normal(sig_k)
    an = fabric.contact_anisotropies(c, fabric.contacts_in_volume(c, p, cv))
    z, zr, rattlers = fabric.coordination(c, p, cv)
    return dict(phi=packing.packing_fraction(p, cv), mu=mu, sigma_t=st, sigma_n=sn,
                sigma_t_kinetic=stk, sigma_n_kinetic=snk,
                sigma_t_wall=-s.wall.state[wl.FX] / s.length_x,
                sigma_n_wall=s.wall.state[wl.FY] / s.length_x,
                q_over_p=stress.q_over_p(sig), gamma_dot=gdot, profile_r2=r2,
                I=float(rheology.inertial_number(gdot, sn, d_mean, rho_s)),
                a_c=an["a_c"], a_n=an["a_n"], a_t=an["a_t"], theta_c=an["theta_c"],
                theta_n=an["theta_n"], theta_t=an["theta_t"],
                mu_b5=float(rheology.mu_from_anisotropies(an["a_c"], an["a_n"], an["a_t"])),
                Z=z, Z_no_rattlers=zr, rattler_fraction=rattlers, gap=y_t - y_b,
                cv_height=cv.y1 - cv.y0)


def profile_on_slices(s: DEMSystem, cv: packing.ControlVolume, n_slices: int) -> np.ndarray:
    """Mean x-velocity of the free grains on ``n_slices`` equal slices of ``cv`` [m s-1]: a
    fixed number of slices of the (moving) control volume, so that samples can be averaged
    (the homogeneity test of :mod:`simulator.diagnostics.steady` reads the mean profile)."""
    edges = np.linspace(cv.y0, cv.y1, n_slices + 1)
    return profile.velocity_profile(s.particles, edges)[1]
