"""The settings of a shear-cell case, by kind, with their defaults in this one documented place.

Case file (YAML), as the workflow writes it and ``python -m simulator run`` reads it::

    scene: shear_cell
    physical: {eta_f: 1.0e-3, gamma_dot: 5.6, sigma_s: 20.0, density_ratio: 2.5, group: gamma_dot}
    resolution: {d_over_dx: 8}       # optional blocks: only what differs from the defaults
    setup: {n_grains: 400}

- ``physical``: the four control values of the paper (eta_f, gamma_dot, sigma_s, r) and the fluid
  density and grain size;
- ``material``: the grains' contact law (friction, restitution, stiffness, tangential spring);
- ``resolution``: the lattice (d/dx, the gap between contact and hydrodynamic radii, the Mach and
  tau bounds, the MRT bulk rate);
- ``run``: how long a case runs and what it averages (ramp, transient, averaging, the most
  strain, the sampling, the control volume);
- ``setup``: the cell and how it is driven and started (size, drive, drainage, start state and the
  constants that start uses, seed).

Why each default has the value it has (the convergence and gap studies, the run-length and
drainage measurements) is recorded in ``docs/records/``; the test or study that justifies a
number is named where the number is used.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, fields

from simulator import units
from simulator.config import ConfigError, described, from_mapping, to_mapping
from simulator.coupling.boundary import Boundary
from simulator.coupling.light import VIRTUAL_MASS_MAX
from simulator.coupling.mapping import GAP_MIN_LU
from simulator.dem.contacts import DEFAULT_KT_RATIO

ETA_WATER = 1.0e-3  # Pa s, the paper's eta_w
RHO_WATER = 1000.0  # kg m-3


class Drive(enum.Enum):
    """How the imposed shear reaches the grains (:mod:`simulator.scenes.shear_cell.boundaries`)."""

    ROUGH_TOP = "rough_top"
    FLUID_BOUNDARY = "fluid_boundary"


class Drain(enum.Enum):
    """The faces of the granular column open to clear fluid."""

    TOP = "top"
    BOTH = "both"


class Start(enum.Enum):
    """The packing the shear starts from (:mod:`simulator.scenes.shear_cell.plan`)."""

    EQ3 = "eq3"
    COMPACTED = "compacted"


def _positive(obj, *names):
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"key {name!r} must be a finite number > 0 (got {value!r})")


def _at_least(obj, bound, *names):
    for name in names:
        if not getattr(obj, name) >= bound:
            raise ValueError(f"key {name!r} must be >= {bound:g}, got {getattr(obj, name)!r}")


@dataclass(frozen=True)
class Physical:
    """The control parameters of a case, in SI (DATA.md names in the outputs)."""

    eta_f: float = described(ETA_WATER, "fluid dynamic viscosity eta_f [Pa s] (water: 1e-3)")
    gamma_dot: float = described(1.0, "imposed shear rate [s-1] (written as gamma_dot_imposed)")
    sigma_s: float = described(50.0, "confining stress applied by the top wall [Pa]")
    density_ratio: float = described(2.5, "r = rho_s / rho_f [1]")
    rho_f: float = described(RHO_WATER, "fluid density [kg m-3]")
    d_mean: float = described(2.5e-3, "mean grain diameter d [m] (dmin = 0.6 dmax)")
    group: str = described("", "campaign group the case belongs to (Fig. 2 legend)")

    def __post_init__(self):
        _positive(self, "eta_f", "gamma_dot", "sigma_s", "density_ratio", "rho_f", "d_mean")

    @property
    def rho_s(self) -> float:
        return self.density_ratio * self.rho_f

    @property
    def nu_f(self) -> float:
        """Kinematic viscosity [m2 s-1]."""
        return self.eta_f / self.rho_f


@dataclass(frozen=True)
class Material:
    """The grains' contact law: eqs. (A9), (A10) with a tangential spring
    (:mod:`simulator.dem.contacts`)."""

    mu_s: float = described(0.4, "grain-grain friction coefficient (the flat top wall of the "
                            "fluid_boundary drive is frictionless, as in the paper)")
    restitution: float = described(0.5, "normal restitution coefficient e in (0, 1]")
    stiffness_ratio: float = described(1000.0, "kappa = kn / sigma_s")
    kt_ratio: float = described(DEFAULT_KT_RATIO, "tangential spring stiffness kt / kn (0: the "
                                "paper's law A10 without spring)")
    zeta_t: float | None = described(None, "tangential damping ratio of eq. (A10); null: the "
                                     "normal damping ratio of the restitution")

    def __post_init__(self):
        _positive(self, "stiffness_ratio")
        if not 0.0 < self.restitution <= 1.0:
            raise ValueError(f"key 'restitution' must lie in (0, 1], got {self.restitution!r}")
        _at_least(self, 0.0, "mu_s", "kt_ratio")
        if self.zeta_t is not None:
            _at_least(self, 0.0, "zeta_t")


@dataclass(frozen=True)
class Resolution:
    """The lattice and the fluid solver's numbers."""

    d_over_dx: float = described(8.0, "mean diameter over lattice spacing")
    gap_d: float = described(1 / 7, "contact radius minus hydrodynamic radius, over the mean "
                             "diameter: keeps fluid between touching grains and sets the bed's "
                             "permeability; fixed in d so that the pore geometry does not change "
                             "with d_over_dx (1.14 nodes at 8)")
    mach_max: float = described(0.03, "largest lattice Mach number of the fluid (the shear "
                                "cell's moving grains need less than units.MACH_MAX)")
    tau_min: float = described(units.TAU_MIN, "lowest relaxation time allowed")
    tau_max: float = described(units.TAU_MAX, "highest relaxation time allowed (sets dt of "
                               "viscous fluids)")
    bulk_rate: float | None = described(1.5, "MRT rate s_e = s_eps of the energy moments (bulk "
                                        "viscosity), in (0, 2); null: s_nu = 1/tau. 1.5 damps the "
                                        "low-tau regrowth of an undriven packing, which s_nu "
                                        "leaves growing")
    virtual_mass: float = described(0.0, "virtual-mass coefficient C_V of the explicit "
                                    "coupling (simulator.coupling.light): adds C_V rho_f pi r_h^2 "
                                    "to both sides of each free grain's equation of motion, for "
                                    "grains lighter than the explicit coupling's bound; 0: off")
    boundary: Boundary = described(Boundary.BOUNCE_BACK, "grains' boundary in the fluid: "
                                   "bounce_back (halfway rule, the disk as a staircase of nodes) "
                                   "or interpolated (linear interpolation to the exact circle of "
                                   "radius r_h, Ginzburg & d'Humieres 2003)")

    def __post_init__(self):
        _positive(self, "d_over_dx", "gap_d", "mach_max")
        if not 0.0 <= self.virtual_mass <= VIRTUAL_MASS_MAX:
            raise ValueError(f"key 'virtual_mass' must lie in [0, {VIRTUAL_MASS_MAX:g}] (larger C_V "
                             f"destabilised every density ratio tried), got {self.virtual_mass!r}")
        if self.bulk_rate is not None and not 0.0 < self.bulk_rate < 2.0:
            raise ValueError(f"key 'bulk_rate' must lie in (0, 2) (a relaxation rate; 2 is "
                             f"undamped) or be null for s_nu = 1/tau, got {self.bulk_rate!r}")
        units.StabilityWindow(self.tau_min, self.tau_max, self.mach_max)  # validates them
        if self.gap_lu < GAP_MIN_LU:
            raise ValueError(
                f"key 'gap_d' = {self.gap_d:g} is {self.gap_lu:.3g} lattice spacings at d_over_dx = "
                f"{self.d_over_dx:g}, below the {GAP_MIN_LU:.4f} that keeps a fluid node between "
                f"touching grains: use gap_d >= {GAP_MIN_LU / self.d_over_dx:.4g} or a finer lattice")

    @property
    def gap_lu(self) -> float:
        """The gap in lattice spacings (fixed in d, so it grows with d_over_dx)."""
        return self.gap_d * self.d_over_dx

    @property
    def window(self) -> units.StabilityWindow:
        return units.StabilityWindow(self.tau_min, self.tau_max, self.mach_max)


@dataclass(frozen=True)
class Run:
    """How long a case runs and what it averages."""

    ramp_strain: float = described(0.5, "strain over which the imposed shear rate ramps from zero")
    transient_strain: float = described(1.0, "strain discarded at least before steady-state "
                                        "detection")
    averaging_strain: float = described(3.0, "strain averaged over in steady state")
    max_strain: float = described(30.0, "the most strain a case may run: past ramp + transient "
                                  "+ averaging it goes on, half a strain at a time, until its "
                                  "steady-state test passes (a viscous packing dilates slowly: "
                                  "the pore fluid must flow in through the bed)")
    sample_strain: float = described(0.02, "strain between two samples of the time series")
    excluded_layers: int = described(5, "grain layers next to each wall left out of the control "
                                     "volume")
    snapshot_strain: float | None = described(None, "strain between two snapshots of the grains, "
                                              "contacts and fluid fields (snapshots/, for "
                                              "python -m simulator movie); null: only the final "
                                              "one (snapshot.nc)")

    def __post_init__(self):
        _positive(self, "averaging_strain", "sample_strain")
        _at_least(self, 0.0, "ramp_strain", "transient_strain")
        if not (isinstance(self.excluded_layers, int) and self.excluded_layers >= 0):
            raise ValueError(f"key 'excluded_layers' must be an integer >= 0, got "
                             f"{self.excluded_layers!r}")
        if self.snapshot_strain is not None:
            _positive(self, "snapshot_strain")
        if not self.max_strain >= self.planned_strain:
            raise ValueError(f"key 'max_strain' = {self.max_strain!r} is below ramp + transient + "
                             f"averaging = {self.planned_strain:g}: raise it or shorten those")

    @property
    def planned_strain(self) -> float:
        """The shortest run: ramp, transient and one averaging window."""
        return self.ramp_strain + self.transient_strain + self.averaging_strain


@dataclass(frozen=True)
class Setup:
    """The cell, its drive and its start."""

    n_grains: int = described(200, "number of free grains")
    length_x_d: float = described(10.0, "periodic cell length along the flow, in mean diameters")
    fluid_height_ratio: float = described(1.25, "height of the fluid domain over the height of the "
                                          "granular column after compaction")
    drive: Drive = described(Drive.ROUGH_TOP, "how the shear reaches the grains: 'rough_top' (a "
                             "rough top wall moving with the fluid's Couette profile) or "
                             "'fluid_boundary' (the paper's literal set-up: a flat frictionless "
                             "top wall, the gradient imposed on the fluid only)")
    drain: Drain = described(Drain.TOP, "faces of the granular column open to clear fluid: 'top' "
                             "(the paper's: the rough bottom layer is stuck to the box floor, so a "
                             "dilating bed draws fluid in through the top wall only) or 'both' "
                             "(the bottom layer stands on a clear fluid layer held at the pressure "
                             "of the clear fluid above, so the fluid comes in through both faces)")
    start: Start = described(Start.EQ3, "the packing the shear starts from: 'eq3' (the "
                             "dry-compacted column stretched upwards, affinely, to the Phi that "
                             "eq. (3) gives at the imposed I and Iv with the constants start_phi_c, "
                             "start_a, start_alpha_v, so that a viscous bed need not draw the fluid "
                             "of its whole dilation in through the bed) or 'compacted' (the "
                             "dry-compacted column)")
    start_phi_c: float = described(0.8137, "Phi_c of eq. (3) for the start 'eq3': an input that "
                                   "places the start, not a result")
    start_a: float = described(0.40, "a of eq. (3) for the start 'eq3': an input that places the "
                               "start, not a result")
    start_alpha_v: float = described(1.18, "alpha_v of eq. (1) for the start 'eq3': an input that "
                                     "places the start, not a result")
    seed: int = described(0, "random seed of the packing")

    def __post_init__(self):
        _positive(self, "n_grains", "length_x_d")
        if not self.fluid_height_ratio >= 1.0:
            raise ValueError(f"key 'fluid_height_ratio' must be >= 1 (the fluid fills a larger "
                             f"domain than the grains), got {self.fluid_height_ratio!r}")
        if not 0.0 < self.start_phi_c < 1.0:
            raise ValueError(f"key 'start_phi_c' must lie in (0, 1), got {self.start_phi_c!r}")
        _at_least(self, 0.0, "start_a", "start_alpha_v")


#: the blocks of a case file besides ``physical``, in the order a case file lists them
KINDS = {"material": Material, "resolution": Resolution, "run": Run, "setup": Setup}
#: what each block holds, for the workflow's schema and the documentation
KIND_DESCRIPTIONS = {
    "material": "the grains' contact law (friction, restitution, stiffness, tangential spring)",
    "resolution": "the lattice (d/dx, gap, Mach and tau bounds, MRT bulk rate)",
    "run": "how long a case runs and what it averages (strains, sampling, control volume)",
    "setup": "the cell, its drive and its start (size, drive, drainage, start state, seed)",
}


def case_key(physical: Physical) -> str:
    """Identifier of a case from its four control values, e.g. ``eta0.001_gd5.6_s20_r2.5``."""
    def num(x: float) -> str:  # compact, filesystem-safe, exact enough
        return f"{x:.4g}".replace("+", "")

    return (f"eta{num(physical.eta_f)}_gd{num(physical.gamma_dot)}_s{num(physical.sigma_s)}"
            f"_r{num(physical.density_ratio)}")


@dataclass(frozen=True)
class Case:
    """One shear-cell case: its control values and its settings by kind. The key is made of the
    four control values alone, so two files that differ only in their settings describe the same
    physical case (the convergence study runs such variants under its own folders)."""

    physical: Physical
    material: Material = field(default_factory=Material)
    resolution: Resolution = field(default_factory=Resolution)
    run: Run = field(default_factory=Run)
    setup: Setup = field(default_factory=Setup)

    @property
    def key(self) -> str:
        return case_key(self.physical)

    def to_mapping(self) -> dict:
        """The case file's content; each settings block only where it differs from the defaults."""
        out = {"scene": "shear_cell", "physical": to_mapping(self.physical, only_changed=False)}
        for kind in KINDS:
            changed = to_mapping(getattr(self, kind))
            if changed:
                out[kind] = changed
        return out

    def settings_attrs(self) -> dict:
        """Every setting as a flat ``<kind>_<key>`` attribute (netCDF has no None: "null")."""
        return {f"{kind}_{k}": "null" if v is None else v
                for kind in KINDS for k, v in to_mapping(getattr(self, kind), False).items()}


#: setting key -> its kind (every key is unique across the kinds)
KIND_OF = {f.name: kind for kind, cls in KINDS.items() for f in fields(cls)}


def _former_numerics_message(numerics) -> str:
    keys = sorted(numerics) if isinstance(numerics, dict) else []
    moved = [f"numerics.{k} -> {KIND_OF[k]}.{k}" for k in keys if k in KIND_OF]
    return ("the 'numerics' block was split by kind into 'material', 'resolution', 'run' and "
            "'setup'" + (": " + ", ".join(moved) if moved else "")
            + " (keys and defaults: simulator/scenes/shear_cell/settings.py)")


def case_from_mapping(data: dict) -> Case:
    """Validate a case mapping (without its ``scene`` key); errors name the key."""
    if not isinstance(data, dict):
        raise ConfigError(f"case: expected a mapping with 'physical' and the settings blocks "
                          f"{sorted(KINDS)}, got {data!r}")
    if "numerics" in data:
        raise ConfigError(_former_numerics_message(data["numerics"]))
    unknown = sorted(set(data) - {"physical", *KINDS})
    if unknown:
        raise ConfigError(f"unknown key {unknown[0]!r}; a case has the keys 'physical', "
                          + ", ".join(repr(k) for k in KINDS))
    if "physical" not in data:
        raise ConfigError("missing key 'physical' (eta_f, gamma_dot, sigma_s, density_ratio, ...)")
    physical = from_mapping(Physical, data["physical"], "physical.")
    blocks = {kind: from_mapping(cls, data.get(kind) or {}, f"{kind}.") for kind, cls in KINDS.items()}
    return Case(physical, **blocks)
