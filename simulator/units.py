"""Physical (SI) to lattice units, and the stability window of the fluid solver.

The one place where SI parameters become lattice units. Lattice units: dx = dt = 1 and the
fluid's reference density rho_f = 1, so

    dx_si = d_si / (d/dx),  nu_lu = nu_si dt_si / dx_si^2 = (tau - 1/2)/3,
    u_lu = u_si dt_si / dx_si,  stress_lu = stress_si dt_si^2 / (rho_f dx_si^2), ...

The time step is the largest the window allows: it is bounded by the Mach number of the fastest
fluid speed (in the frame of zero mean velocity) and by tau_max; the resulting tau must not fall
below tau_min. A request outside the window is refused before any step runs, with the bound and
the smallest change that satisfies it.

Measured bounds (tests/test_units.py and tests/lbm/test_stability_window.py justify each):

- ``TAU_MIN = 0.505``: the doubly periodic shear layer (64^2, Mach 0.1, ten turnover times,
  layer sharpness kappa = 10 ... 80) stays stable with the default MRT rates at tau = 0.505 for
  every kappa, and blows up at tau = 0.503 for kappa >= 40 (0.502 for kappa = 20). Poiseuille
  with Lambda = 3/16 is exact to O(Ma^2) down to tau = 0.51.
- ``TAU_MAX = 5``: the magic parameter keeps halfway walls in place for any tau (Poiseuille
  exact at tau = 5 in the tests), but the error of unsteady flows grows like (tau - 1/2) dt; the
  Taylor-Green decay rate at 64^2 is still within 1 % at tau = 5.
- ``MACH_MAX = 0.1``: compressibility errors scale as Ma^2 (measured in the Couette and
  Poiseuille tests); 0.1 keeps them at the 1 % level.
- ``VISCOUS_STRESS_MAX = 1e-4``: the imposed shear's viscous stress over the lattice pressure
  scale, 3 nu_lu gamma_dot_lu. In a dense sheared packing the fluid squeezed through one-node
  pore throats turns it into density excursions (lubrication pressure / rho c_s^2). Measured on
  a small shear cell (60 grains, d/dx = 6, eta_f = 0.1 Pa s, gamma_dot = 1 s-1, one strain):
  largest excursion 17 % at 1e-3, 7.7 % at 3e-4, 3.6 % at 1e-4 (median 9 %, 4.6 %, 1.6 %).
  It binds for moderately viscous fluids at the Mach bound; the most viscous cases are bound
  by tau_max first.
- ``SOLID_MACH_MAX = 0.05``: a solid moving across the lattice covers and uncovers nodes every
  few steps, and each change is an acoustic pulse of amplitude ~ its Mach number. Measured
  (tests/test_moving_solids.py): a lone disk (d/dx = 8) translating at Ma 0.025 / 0.05 / 0.1
  gives max |rho - 1| = 0.009 / 0.019 / blow-up past 0.1 at tau = 0.51, and 0.011 / 0.023 /
  0.047 at tau = 2; the glued bottom layer of a dense water shear cell (tau 0.507) sliding at
  Ma 0.075 drove the density past 0.1. Half the fluid's Mach bound keeps the pulses near 2 %.
  The same window holds for the interpolated grain boundary (``boundary: interpolated``), whose
  wall moves through the link fractions rather than node by node: on the same disk over 1000
  steps, max |rho - 1| = 0.018 (staircase 0.025) at Ma 0.05 and tau = 0.51, 0.046 at Ma 0.1
  where the staircase blows up, and below tau_min (0.503) it ran at every Ma up to 0.1 (peak
  0.064) where the staircase stopped from Ma 0.05; from tau = 0.6 the two agree within 0.011.
  Neither tau_min (a property of the fluid: the shear layer above has no grains) nor this
  bound is the one that stops an interpolated run first, so both are kept as they are.
- ``CONFINING_STRESS_MAX = 0.05``: the confining stress over the lattice pressure scale,
  sigma_s / (rho_f c_s^2) with c_s = dx / (sqrt(3) dt) the lattice sound speed in SI. The
  grains transmit sigma_s through the fluid in their pores as transient pore pressure, which
  the LBM can only carry as a density change, so the density excursions scale with this
  ratio. Measured on the default campaign (200 grains, d/dx = 8, Mach 0.03, 33 cases run):
  every case up to 0.083 ran; the four at 0.18, 0.21, 0.33 and 0.80 (slow shear, hence large
  dt, of low-viscosity fluids) were stopped by the density guard (|rho - 1| > 0.1) after
  5000-14000 steps. It bounds dt by dx (beta rho_f / (3 sigma_s))^(1/2); with tau_min it
  limits water at d/dx = 8 to sigma_s <~ 60 Pa, whatever the shear rate.
- ``COMBINED_STRESS_MAX = 1.25``: the two stress ratios above, each over its own bound, may sum
  to 1.25 at most. Both are density excursions of the same pore fluid (lubrication pressure
  and transmitted confinement) and they add. Measured on the default campaign (gap_d = 1/7,
  76 cases run) before this bound: where one ratio is at its bound and the other small (water,
  sum <= 1.08) the peak |rho - 1| was 0.038-0.059; with the viscous one at its bound it rose
  with the confining one: sums 1.36, 1.36, 1.71 gave 0.064, 0.068, 0.080, and 0.2 Pa s at
  0.56 s-1 and 50 Pa (sum 1.89) was stopped by the density guard at 0.1018. An excursion of
  a given pressure scales like dt^2, so at 1.25 that case should peak near 0.1018 x 1.25 /
  1.89 = 0.067; measured with the bound, it ran, steady, at a peak of 0.055. Only slowly
  sheared viscous cases reach the sum: 4 of the 77 default cases (1.04-1.23x the steps),
  and the stability study's 0.75-node gap, which the density guard stopped before and which
  now runs at a peak of 0.052.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from simulator.lbm.lattice import CS2

TAU_MIN = 0.505
TAU_MAX = 5.0
MACH_MAX = 0.1
VISCOUS_STRESS_MAX = 1e-4
SOLID_MACH_MAX = 0.05
CONFINING_STRESS_MAX = 0.05
COMBINED_STRESS_MAX = 1.25
CS_LU = math.sqrt(CS2)


class StabilityError(ValueError):
    """A requested simulation lies outside the stability window; the message names the fix."""


def _positive(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} must be a number") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name}={value!r} must be a finite number > 0")
    return v


def _non_negative(name: str, value: float, what: str) -> float:
    """``value`` as a float, refused unless finite and >= 0 (``what`` names the quantity)."""
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"{name}={value!r} must be a finite {what} >= 0")
    return v


def _fluid_inputs(d_si, d_over_dx, nu_si, rho_si) -> tuple[float, float, float, float]:
    """The four inputs every fluid lattice starts from, each a finite number > 0."""
    return (_positive("d_si", d_si), _positive("d_over_dx", d_over_dx),
            _positive("nu_si", nu_si), _positive("rho_si", rho_si))


@dataclass(frozen=True)
class StabilityWindow:
    """Bounds on the lattice parameters: tau in [tau_min, tau_max], Mach <= mach_max."""

    tau_min: float = TAU_MIN
    tau_max: float = TAU_MAX
    mach_max: float = MACH_MAX
    viscous_stress_max: float = VISCOUS_STRESS_MAX
    solid_mach_max: float = SOLID_MACH_MAX
    confining_stress_max: float = CONFINING_STRESS_MAX
    combined_stress_max: float = COMBINED_STRESS_MAX

    def __post_init__(self):
        if not (0.5 < self.tau_min < self.tau_max):
            raise ValueError(f"stability window needs 0.5 < tau_min < tau_max, got "
                             f"tau_min={self.tau_min}, tau_max={self.tau_max}")
        if not (0.0 < self.mach_max < 1.0):
            raise ValueError(f"mach_max={self.mach_max} must lie in (0, 1); 0.1 is the default")
        if not (self.viscous_stress_max > 0.0):
            raise ValueError(f"viscous_stress_max={self.viscous_stress_max} must be > 0")
        if not (0.0 < self.solid_mach_max < 1.0):
            raise ValueError(f"solid_mach_max={self.solid_mach_max} must lie in (0, 1)")
        if not (self.confining_stress_max > 0.0):
            raise ValueError(f"confining_stress_max={self.confining_stress_max} must be > 0")
        if not (self.combined_stress_max >= 1.0):
            raise ValueError(f"combined_stress_max={self.combined_stress_max} must be >= 1 (a "
                             f"sum of two ratios each <= 1; 1 bounds the sum as tightly as each)")


@dataclass(frozen=True)
class LatticeUnits:
    """Conversion factors: lattice spacing, time step, and the fluid density that maps to 1."""

    dx_si: float  # m
    dt_si: float  # s
    rho_si: float  # kg m-3

    def __post_init__(self):
        for name in ("dx_si", "dt_si", "rho_si"):
            _positive(name, getattr(self, name))

    # lattice <- SI
    def length_lu(self, l_si: float) -> float:
        return l_si / self.dx_si

    def time_lu(self, t_si: float) -> float:
        return t_si / self.dt_si

    def velocity_lu(self, u_si: float) -> float:
        return u_si * self.dt_si / self.dx_si

    def nu_lu(self, nu_si: float) -> float:
        return nu_si * self.dt_si / self.dx_si**2

    def density_lu(self, rho_si: float) -> float:
        return rho_si / self.rho_si

    def stress_lu(self, p_si: float) -> float:
        return p_si * self.dt_si**2 / (self.rho_si * self.dx_si**2)

    def force_density_lu(self, f_si: float) -> float:
        """Body force per unit volume (N m-3) to lattice units."""
        return f_si * self.dt_si**2 / (self.rho_si * self.dx_si)

    def force_lu(self, f_si: float) -> float:
        """Force per unit depth of the 2D system (N m-1) to lattice units."""
        return f_si * self.dt_si**2 / (self.rho_si * self.dx_si**3)

    # SI <- lattice
    def length_si(self, l_lu: float) -> float:
        return l_lu * self.dx_si

    def time_si(self, t_lu: float) -> float:
        return t_lu * self.dt_si

    def velocity_si(self, u_lu: float) -> float:
        return u_lu * self.dx_si / self.dt_si

    def nu_si(self, nu_lu: float) -> float:
        return nu_lu * self.dx_si**2 / self.dt_si

    def density_si(self, rho_lu: float) -> float:
        return rho_lu * self.rho_si

    def stress_si(self, p_lu: float) -> float:
        return p_lu * self.rho_si * self.dx_si**2 / self.dt_si**2

    def force_density_si(self, f_lu: float) -> float:
        return f_lu * self.rho_si * self.dx_si / self.dt_si**2

    def force_si(self, f_lu: float) -> float:
        return f_lu * self.rho_si * self.dx_si**3 / self.dt_si**2


@dataclass(frozen=True)
class FluidLattice:
    """The outcome of the conversion: units, relaxation time and the margins to the window."""

    units: LatticeUnits
    tau: float
    mach: float  # of the fastest fluid speed given
    window: StabilityWindow

    @property
    def margins(self) -> dict:
        """Distance to each bound (positive inside the window)."""
        return {"tau_minus_tau_min": self.tau - self.window.tau_min,
                "tau_max_minus_tau": self.window.tau_max - self.tau,
                "mach_max_minus_mach": self.window.mach_max - self.mach}


def fluid_lattice(*, d_si: float, d_over_dx: float, nu_si: float, rho_si: float,
                  u_max_si: float, gamma_dot_si: float = 0.0, u_solid_max_si: float = 0.0,
                  stress_si: float = 0.0,
                  window: StabilityWindow = StabilityWindow()) -> FluidLattice:
    """Lattice for a fluid of kinematic viscosity ``nu_si`` whose fastest speed is ``u_max_si``,
    sheared at ``gamma_dot_si`` (0: no imposed shear), with solids moving at up to
    ``u_solid_max_si`` (0: none) and grains confined at ``stress_si`` [Pa] (0: none).

    dx = d/(d/dx). The time step is the largest allowed: dt = min(dt_Mach, dt_tau_max, dt_visc,
    dt_solid, dt_stress) with dt_Mach = Ma_max c_s dx / u_max, dt_tau_max = (tau_max - 1/2)
    dx^2 / (3 nu), dt_visc = (P_max dx^2 / (3 nu gamma_dot))^(1/2) (``viscous_stress_max``),
    dt_solid = Ma_solid_max c_s dx / u_solid_max and dt_stress = dx (beta rho / (3 sigma))^(1/2)
    (``confining_stress_max`` = beta), and, where both a shear and a stress are given, the sum
    of the two stress ratios over their bounds at most ``combined_stress_max`` = S:
    dt_combined = (S / (3 nu gamma_dot / (P_max dx^2) + 3 sigma / (beta rho dx^2)))^(1/2). Refused if the
    resulting tau = 1/2 + 3 nu dt / dx^2 is below tau_min; since at the Mach bound
    tau - 1/2 = 3 nu Ma_max c_s / (u_max dx), the message gives the resolution that fixes it.
    """
    d_si, d_over_dx, nu_si, rho_si = _fluid_inputs(d_si, d_over_dx, nu_si, rho_si)
    u_max_si = _non_negative("u_max_si", u_max_si, "speed")
    gamma_dot_si = _non_negative("gamma_dot_si", gamma_dot_si, "shear rate")
    u_solid_max_si = _non_negative("u_solid_max_si", u_solid_max_si, "speed")
    stress_si = _non_negative("stress_si", stress_si, "stress")
    dx = d_si / d_over_dx
    dt_tau_max = (window.tau_max - 0.5) * dx**2 / (3.0 * nu_si)
    dt = dt_tau_max
    if u_max_si > 0.0:
        dt = min(dt, window.mach_max * CS_LU * dx / u_max_si)
    if gamma_dot_si > 0.0:
        # The viscous stress of the imposed shear in units of the lattice pressure scale,
        # rho nu_lu gamma_dot_lu / (rho c_s^2) = 3 nu dt^2 gamma_dot / dx^2, is what pore flow
        # amplifies into density excursions in a dense packing (squeezed one-node gaps).
        dt = min(dt, math.sqrt(window.viscous_stress_max * dx**2 / (3.0 * nu_si * gamma_dot_si)))
    if u_solid_max_si > 0.0:
        dt = min(dt, window.solid_mach_max * CS_LU * dx / u_solid_max_si)
    dt_stress = math.inf
    if stress_si > 0.0:
        # sigma / (rho c_s^2) <= beta with c_s = dx / (sqrt(3) dt)
        dt_stress = dx * math.sqrt(window.confining_stress_max * rho_si / (3.0 * stress_si))
        dt = min(dt, dt_stress)
    dt_combined = math.inf
    if stress_si > 0.0 and gamma_dot_si > 0.0:
        # Both ratios are density excursions of the same pore fluid, and they add (module doc).
        load = (3.0 * nu_si * gamma_dot_si / (window.viscous_stress_max * dx**2)
                + 3.0 * stress_si / (window.confining_stress_max * rho_si * dx**2))
        dt_combined = math.sqrt(window.combined_stress_max / load)
        dt = min(dt, dt_combined)
    tau = 0.5 + 3.0 * nu_si * dt / dx**2
    if tau < window.tau_min:
        needed = d_over_dx * (window.tau_min - 0.5) / (tau - 0.5)
        if dt == dt_combined:  # dt ~ dx as at the stress bound, so tau - 1/2 ~ 1/dx too
            bound = (f"the combined stress bound (sigma_s / (rho c_s^2)) / "
                     f"{window.confining_stress_max} + (3 nu dt^2 gamma_dot / dx^2) / "
                     f"{window.viscous_stress_max} <= {window.combined_stress_max} (sigma_s = "
                     f"{stress_si:.3g} Pa, nu = {nu_si:.3g} m2 s-1, gamma_dot = "
                     f"{gamma_dot_si:.3g} s-1, d/dx = {d_over_dx:g})")
            other = "or a lower confining stress, a lower shear rate or a higher viscosity"
        elif dt == dt_stress:  # tau - 1/2 = nu (3 beta rho / sigma)^(1/2) / dx: also ~ 1/dx
            bound = (f"the confining-stress bound sigma_s / (rho c_s^2) <= "
                     f"{window.confining_stress_max} (sigma_s = {stress_si:.3g} Pa, nu = "
                     f"{nu_si:.3g} m2 s-1, d/dx = {d_over_dx:g})")
            other = "or a lower confining stress or higher viscosity"
        else:
            bound = (f"the Mach bounds Ma_max = {window.mach_max}, Ma_solid_max = "
                     f"{window.solid_mach_max} (nu = {nu_si:.3g} m2 s-1, fastest fluid speed "
                     f"{u_max_si:.3g} m s-1, fastest solid {u_solid_max_si:.3g} m s-1, d/dx = "
                     f"{d_over_dx:g})")
            other = "or a lower speed or higher viscosity"
        raise StabilityError(
            f"tau = {tau:.6g} is below tau_min = {window.tau_min} at {bound}. Smallest fix: "
            f"d/dx >= {math.ceil(needed * 1000) / 1000:g} (tau - 1/2 grows like 1/dx at that bound), "
            f"{other}.")
    units = LatticeUnits(dx_si=dx, dt_si=dt, rho_si=rho_si)
    mach = units.velocity_lu(u_max_si) / CS_LU
    return FluidLattice(units=units, tau=tau, mach=mach, window=window)


def fluid_lattice_from_tau(*, d_si: float, d_over_dx: float, nu_si: float, rho_si: float,
                           tau: float, u_max_si: float,
                           window: StabilityWindow = StabilityWindow()) -> FluidLattice:
    """Lattice for a requested tau: dt = (tau - 1/2) dx^2 / (3 nu). Refused outside the window."""
    d_si, d_over_dx, nu_si, rho_si = _fluid_inputs(d_si, d_over_dx, nu_si, rho_si)
    tau = float(tau)
    if not (window.tau_min <= tau <= window.tau_max):
        raise StabilityError(f"tau = {tau:g} lies outside the window [{window.tau_min}, "
                             f"{window.tau_max}]; choose tau in it")
    dx = d_si / d_over_dx
    dt = (tau - 0.5) * dx**2 / (3.0 * nu_si)
    units = LatticeUnits(dx_si=dx, dt_si=dt, rho_si=rho_si)
    mach = units.velocity_lu(float(u_max_si)) / CS_LU
    if mach > window.mach_max:
        # At fixed tau, dt ~ dx^2, so Ma ~ dx: refining by the Mach ratio fixes it.
        # Rounded towards the safe side, so that the printed values themselves pass.
        needed = math.ceil(d_over_dx * mach / window.mach_max * 1e4) / 1e4
        tau_ok = math.floor((0.5 + (tau - 0.5) * window.mach_max / mach) * 1e6) / 1e6
        lower_tau = (f"tau <= {tau_ok:g}, or " if tau_ok >= window.tau_min else
                     f"(lowering tau would cross tau_min = {window.tau_min}) ")
        raise StabilityError(
            f"Mach = {mach:.4g} exceeds Mach_max = {window.mach_max} at tau = {tau:g}, "
            f"d/dx = {d_over_dx:g}. Smallest fix: {lower_tau}d/dx >= {needed:g}.")
    return FluidLattice(units=units, tau=tau, mach=mach, window=window)
