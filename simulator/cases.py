"""A case of the campaign: four physical control values (plus the fluid density) and a
numerical block, with the defaults in this one documented place.

Case file (YAML), as the workflow writes it and ``python -m simulator run`` reads it::

    scene: shear_cell
    physical: {eta_f: 1.0e-3, gamma_dot: 5.6, sigma_s: 20.0, density_ratio: 2.5, group: gamma_dot}
    numerics: {d_over_dx: 8, n_grains: 400}      # optional: only what differs from the defaults

The case's key is made of the four physical values alone (:func:`case_key`), so two files that
differ only in their numerics describe the same physical case (the convergence study runs such
variants under its own folders).

Why these numerical defaults: the error-versus-cost study, ``snakemake convergence``
(``config/convergence.yaml``, results in ``results/convergence/``), runs an inertial water case
(0.56 s-1, 20 Pa) and a viscous one (0.1 Pa s, 2.8 s-1, 50 Pa) at d/dx = 6, 8, 12, 16, for
120 grains x 6 d and 200 grains x 10 d, each run until steady as a campaign case is (below).
Measured 2026-12-13 (version 0.3.0, 6 min 5 s alone with ``--cores 2``; 13 of the 16 runs
steady):

- no trend with d/dx in any series, for mu or Phi; Phi of the 200-grain water cell at d/dx =
  6, 8, 12, 16: 0.8041, 0.8106, 0.8048, 0.8126 (block SEM ~0.001), mu 0.284, 0.288, 0.293,
  0.296 (SEM ~0.007);
- the run-to-run scatter is larger than the block SEM: four more packings (seeds 1-4) of the
  water case at d/dx = 8 gave Phi = 0.8050, 0.8150, 0.8048, 0.8099 (std 0.0048, 4x the
  SEM) and mu = 0.285, 0.285, 0.307, 0.297 (std 0.011); that std is the statistical error
  of one case, and the differences between levels are of its size;
- so d/dx = 8, the cheapest level whose difference from d/dx = 16 (water: Phi -0.0020, mu
  -0.008) lies within that error and within two block bands (``cheapest.csv``: 8 for both
  water cells); the viscous cell's levels scatter more in mu (0.354-0.389, not monotone);
- an earlier study at a fixed 4.5 strains reported Phi +0.006 ... +0.010 too high at d/dx <= 8
  in the water case: the finer levels were not yet steady then (d/dx = 16: 0.8032 at 4.5
  strains, 0.8126 once steady at 7.5);
- size: at fixed length the 120-grain cell gave mu ~0.01-0.03 above the 200-grain cell in the
  water case; 200 grains in a cell 10 d long, 3 strains averaged after a 1-strain transient.
  Mach 0.03 (fluid): at 0.05 the water case at d/dx = 16 trips the density guard.

Run length: at least ramp + transient + averaging (4.5 strains), then on, half a strain at a
time, until the steady test of :func:`simulator.scenes.shear_cell.steady_window` passes on mu,
Phi, sigma_n and the column height, or ``max_strain`` = 30 is run. Measured alone on one core
(2026-12-13): an inertial case (0.01 Pa s, 2.2 s-1, 50 Pa) passed at 6.5 strains (45 s); a
viscous one (0.5 Pa s, same rate and stress) was still draining at 20 strains (106 s), sigma_n
falling from 3.9 sigma_s (strains 0-2) to 1.3 sigma_s (18-20) and Phi from 0.821 to 0.783
(pore-pressure feedback, :mod:`simulator.scenes.shear_cell`). Why 30 and not 12 (the budget
of version 0.3.0): in that campaign the 14 cases with an imposed eta_f gamma_dot / sigma_s of
0.009-0.35 that ran 12 strains were all still draining, their excess sigma_n / sigma_s - 1
decaying by e every 5-25 strains (median 9.5; a log-linear fit over strains 2-12) and still
0.2-2.3 at the end (10.7 at 0.35); a case steady earlier stops earlier, so a longer budget
only costs where a case has not drained. Measured with 30 (version 0.4.0, the default
campaign from a fresh clone, 64 min 56 s against 38 min 6 s): 63 of 75 cases steady (55 of
74), steady up to an imposed 0.016 (0.007), the 12 left all at >= 0.011; the cases steady
within 12 strains unchanged bitwise. A case that needs more than 30 strains is flagged
``steady = 0`` and the fits leave it out.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from simulator import units
from simulator.coupling.mapping import GAP_MIN_LU
from simulator.scenes.config import described

ETA_WATER = 1.0e-3  # Pa s, the paper's eta_w
RHO_WATER = 1000.0  # kg m-3

DRIVES = ("rough_top", "fluid_boundary")
DRAINS = ("both", "top")
STARTS = ("eq3", "compacted")


def _positive(obj, *names):
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"key {name!r} must be a finite number > 0 (got {value!r})")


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
class Numerics:
    """Numerical settings of a shear-cell case (defaults from the convergence study, see the
    module doc)."""

    n_grains: int = described(200, "number of free grains")
    length_x_d: float = described(10.0, "periodic cell length along the flow, in mean diameters")
    d_over_dx: float = described(8.0, "resolution: mean diameter over lattice spacing")
    gap_d: float = described(1 / 7, "contact radius minus hydrodynamic radius, over the mean "
                             "diameter (keeps fluid between touching grains and sets the bed's "
                             "permeability; fixed in d so that the pore geometry does not change "
                             "with d_over_dx; 1.14 nodes at 8; 1/6 before 0.6.0)")
    fluid_height_ratio: float = described(1.25, "height of the fluid domain over the height of the "
                                   "granular column after compaction")
    bulk_rate: float | None = described(1.5, "MRT rate s_e = s_eps of the energy moments (bulk "
                                        "viscosity), in (0, 2); null: s_nu = 1/tau. 1.5 (the "
                                        "default since 0.5.0) damps the low-tau regrowth of an "
                                        "undriven packing, which s_nu leaves growing; a free "
                                        "one-node shear layer at tau = 0.505 then blows up "
                                        "(README, known defect)")
    stiffness_ratio: float = described(1000.0, "kappa = kn / sigma_s")
    restitution: float = described(0.5, "normal restitution coefficient e in (0, 1]")
    mu_s: float = described(0.4, "grain-grain friction coefficient (0 with the top wall)")
    mach_max: float = described(0.03, "largest lattice Mach number of the fluid (the shear "
                                "cell's moving grains need less than units.MACH_MAX)")
    tau_min: float = described(units.TAU_MIN, "lowest relaxation time allowed")
    tau_max: float = described(units.TAU_MAX, "highest relaxation time allowed (sets dt of viscous fluids)")
    ramp_strain: float = described(0.5, "strain over which the imposed shear rate ramps from zero")
    transient_strain: float = described(1.0, "strain discarded at least before steady-state detection")
    averaging_strain: float = described(3.0, "strain averaged over in steady state")
    max_strain: float = described(30.0, "the most strain a case may run: past ramp + transient "
                                  "+ averaging it goes on, half a strain at a time, until its "
                                  "steady-state test passes (a viscous packing dilates slowly: "
                                  "the pore fluid must flow in through the bed)")
    sample_strain: float = described(0.02, "strain between two samples of the time series")
    excluded_layers: int = described(5, "grain layers next to each wall left out of the control volume")
    drive: str = described("rough_top", "how the shear reaches the grains: 'rough_top' (a rough "
                           "top wall moving with the fluid's Couette profile, the default) or "
                           "'fluid_boundary' (the paper's literal set-up: a flat frictionless top "
                           "wall, the gradient imposed on the fluid only)")
    drain: str = described("top", "faces of the granular column open to clear fluid: 'top' (the "
                           "paper's: the rough bottom layer is stuck to the box floor, so a "
                           "dilating bed draws fluid in through the top wall only) or 'both' "
                           "(since 0.6.2: the bottom layer stands on a clear fluid layer held at "
                           "the pressure of the clear fluid above, so the fluid comes in through "
                           "both faces; shear_cell.DrainedFloor)")
    start: str = described("eq3", "the packing the shear starts from: 'eq3' (the default since "
                           "0.7.0: the dry-compacted column stretched upwards, affinely, to the "
                           "Phi that eq. (3) predicts at the imposed I and Iv with the constants "
                           "start_phi_c, start_a, start_alpha_v, so that a viscous bed need not "
                           "draw the fluid of its whole dilation in through the bed; "
                           "shear_cell.start_phi) or 'compacted' (the dry-compacted column, the "
                           "default before 0.7.0)")
    start_phi_c: float = described(0.8137, "Phi_c of the start 'eq3' (the 0.6.1 default campaign's fit)")
    start_a: float = described(0.40, "a of the start 'eq3' (the 0.6.1 default campaign's fit)")
    start_alpha_v: float = described(1.18, "alpha_v of the start 'eq3' (the 0.6.1 default "
                                     "campaign's fit)")
    seed: int = described(0, "random seed of the packing")

    def __post_init__(self):
        _positive(self, "n_grains", "length_x_d", "d_over_dx", "gap_d", "stiffness_ratio",
                  "mach_max", "averaging_strain", "sample_strain")
        if not self.fluid_height_ratio >= 1.0:
            raise ValueError(f"key 'fluid_height_ratio' must be >= 1 (the fluid fills a larger "
                             f"domain than the grains), got {self.fluid_height_ratio!r}")
        if self.bulk_rate is not None and not 0.0 < self.bulk_rate < 2.0:
            raise ValueError(f"key 'bulk_rate' must lie in (0, 2) (a relaxation rate; 2 is "
                             f"undamped) or be null for s_nu = 1/tau, got {self.bulk_rate!r}")
        if not 0.0 < self.restitution <= 1.0:
            raise ValueError(f"key 'restitution' must lie in (0, 1], got {self.restitution!r}")
        if not self.mu_s >= 0.0:
            raise ValueError(f"key 'mu_s' must be >= 0, got {self.mu_s!r}")
        if self.drive not in DRIVES:
            raise ValueError(f"key 'drive' must be one of {DRIVES}, got {self.drive!r}")
        if self.drain not in DRAINS:
            raise ValueError(f"key 'drain' must be one of {DRAINS}, got {self.drain!r}")
        if self.start not in STARTS:
            raise ValueError(f"key 'start' must be one of {STARTS}, got {self.start!r}")
        if not 0.0 < self.start_phi_c < 1.0:
            raise ValueError(f"key 'start_phi_c' must lie in (0, 1), got {self.start_phi_c!r}")
        for name in ("start_a", "start_alpha_v"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"key {name!r} must be >= 0, got {getattr(self, name)!r}")
        if not (isinstance(self.excluded_layers, int) and self.excluded_layers >= 0):
            raise ValueError(f"key 'excluded_layers' must be an integer >= 0, got {self.excluded_layers!r}")
        for name in ("ramp_strain", "transient_strain"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"key {name!r} must be >= 0, got {getattr(self, name)!r}")
        if not self.max_strain >= self.planned_strain:
            raise ValueError(f"key 'max_strain' = {self.max_strain!r} is below ramp + transient + "
                             f"averaging = {self.planned_strain:g}: raise it or shorten those")
        units.StabilityWindow(self.tau_min, self.tau_max, self.mach_max)  # validates the bounds
        if self.gap_lu < GAP_MIN_LU:
            raise ValueError(
                f"key 'gap_d' = {self.gap_d:g} is {self.gap_lu:.3g} lattice spacings at d_over_dx = "
                f"{self.d_over_dx:g}, below the {GAP_MIN_LU:.4f} that keeps a fluid node between "
                f"touching grains: use gap_d >= {GAP_MIN_LU / self.d_over_dx:.4g} or a finer lattice")

    @property
    def planned_strain(self) -> float:
        """The shortest run: ramp, transient and one averaging window."""
        return self.ramp_strain + self.transient_strain + self.averaging_strain

    @property
    def gap_lu(self) -> float:
        """The gap in lattice spacings. Fixed in d, not in nodes: with a gap of one node the
        hydrodynamic radius r - 1 grows towards r as d/dx is refined, so the pores, the
        permeability and the lubrication between grains change with the resolution (measured:
        at d/dx = 16 with a one-node gap the fluid density guard trips in the squeezed gaps
        near the walls, ~7000 steps into a viscous case that runs with gap_d = 1/6); with
        1/8 (0.75 node at d/dx = 6) a water case blew up (a grain at 0.7 c_s after 15 000 steps).

        The gap is physics, not only numerics: it sets the bed's permeability, hence how fast a
        sheared packing draws in the fluid it needs to dilate (:mod:`simulator.scenes.shear_cell`),
        and how strongly the fluid acts on the grains, hence alpha_v. The default is the
        narrowest gap that d/dx = 8 is shown to resolve, the closest this resolution gets to the
        paper's "at least one fluid node" (at d/dx > 33: ``config/paper.yaml``, gap_d = 0.03):
        1/6 until 0.5.0, 1/7 (1.14 nodes) since 0.6.0, once both cells of the convergence study
        showed no resolution offset at 1/7 (last paragraph). One node, 1/8, is not resolved
        (below). The history, from 1/4 against 1/6, measured 2026-12-13 (version 0.3.0, one
        core per case, 12 strains at most, default numerics otherwise):

        - it drains faster: 0.5 Pa s at 0.56 s-1, 0.2 Pa s at 1.4 s-1 and at 2.8 s-1 / 60 Pa,
          unsteady at 1/6, are steady at 1/4; the whole default campaign with 1/4 had 64
          steady cases of 75 that ran (59 fitted) against 55 of 74 (49) with 1/6;
        - where the fluid hardly acts the gap does not show above the run-to-run scatter (Phi
          std 0.0048, mu std 0.011): water at 0.56 s-1 Phi 0.8121 / 0.8139, mu 0.282 / 0.290
          (1/6 / 1/4); 0.01 Pa s at 2.2 s-1 Phi 0.8008 / 0.7998, mu 0.317 / 0.329;
        - but the fluid acts less: fitted on the same selection (steady, homogeneous, imposed
          eta_f gamma_dot / sigma_s <= 0.007; 56 / 49 cases), alpha_v = 0.56 +- 0.09 with 1/4
          against 0.93 +- 0.16 with 1/6 (the paper, 2.0). A wider gap moves alpha_v away from
          the paper's, so the default keeps the narrow one and pays in unsteady viscous cases
          (flagged, left out of the fits); ``gap_d: 0.25`` is the documented alternative for a
          study that needs the viscous cases drained.

        One node, 1/8 at d/dx = 8 (the paper's rule, but at a quarter of its resolution), was
        tried as the default and reverted. Measured 2026-12-13 (version 0.4.0 numerics with
        ``gap_d: 0.125``: the whole default campaign from a fresh clone, 54 min 12 s, and the
        convergence study at d/dx = 8, 12, 16, since 0.75 node at 6 blew up):

        - alpha_v rose to 1.36 +- 0.23 (0.96 +- 0.12 at 1/6): the trend of 1/4 -> 1/6 goes on;
        - but the convergence study's viscous cell (0.1 Pa s, 2.8 s-1, 50 Pa, 200 grains) no
          longer agrees between d/dx = 8 and 16: Phi 0.810 against 0.791 (4x the run-to-run
          std), mu 0.360 against 0.398; with 1/6 the same cell gave Phi 0.789 / 0.793. The
          one-node throats at d/dx = 8 misrepresent the pore flow: the fitted viscous cases
          (eta_f >= 0.05 Pa s) shear at 0.32-0.78 of the imposed rate, median 0.68 (at 1/6,
          0.55-0.98, median 0.85);
        - the density guard stopped 5 cases (2 at 1/6), four of which run at 1/6: 8 eta_w at
          5.6 s-1 (tau 0.506), 0.2 Pa s at 0.56 s-1 and 0.5 Pa s at 0.28 s-1 (tau 1.5 and 2.8,
          so not the low-tau defect) and 2500 eta_w at 2.8 s-1 and 20 Pa; the light-grain case
          stopped at 1/6 ran. 54 cases steady (63 at 1/6), 52 fitted (57).

        So alpha_v inside the paper's interval at 1/8 rests on a viscous regime that d/dx = 8
        does not resolve; a one-node gap needs the paper's resolution (``config/paper.yaml``).

        With the 0.5.0 code (2026-12-14, the whole case table at 1/4, 1/5, 1/6, 1/7, 1/8; README,
        "alpha_v and the gap") alpha_v follows a power law in the gap, exponent near the 3/2 of
        the squeeze film between two disks, and would reach the paper's 2.0 near gap_d = 0.1:
        about three nodes at the paper's resolution, one more reason to try ``gap_d: 0.1``
        there. 1/7 gave alpha_v = 1.24 +- 0.17 with all 77 cases run (60 steady, 55 fitted).
        Is 1/7 resolved at d/dx = 8? Four packings (seeds 0-3) of each cell of the convergence
        study (200 grains), 8 against 16, differences of the four-packing means (ad hoc runs of
        ``python -m simulator run``, 2026-12-14): viscous (0.1 Pa s, 2.8 s-1, 50 Pa) mu +0.012
        +- 0.014, Phi -0.0036 +- 0.0040; inertial (water, 0.56 s-1, 20 Pa) mu -0.003 +- 0.007,
        Phi +0.0025 +- 0.0019 (1.3 sigma, half the run-to-run std 0.0048). No offset beyond the
        scatter, where 1/8 gave +0.019 in Phi with one packing; and d/dx = 6 (0.86 node) runs
        both cells. So 1/7 is the default since 0.6.0."""
        return self.gap_d * self.d_over_dx

    @property
    def window(self) -> units.StabilityWindow:
        return units.StabilityWindow(self.tau_min, self.tau_max, self.mach_max)


def _num(x: float) -> str:
    """Compact, filesystem-safe, exact-enough text of a number for case keys."""
    return f"{x:.4g}".replace("+", "")


def case_key(physical: Physical) -> str:
    """Identifier of a case from its four control values, e.g. ``eta0.001_gd5.6_s20_r2.5``."""
    return (f"eta{_num(physical.eta_f)}_gd{_num(physical.gamma_dot)}_s{_num(physical.sigma_s)}"
            f"_r{_num(physical.density_ratio)}")


@dataclass(frozen=True)
class Case:
    physical: Physical
    numerics: Numerics = field(default_factory=Numerics)

    @property
    def key(self) -> str:
        return case_key(self.physical)

    def to_mapping(self, scene: str = "shear_cell") -> dict:
        """The case file's content; numerics only where they differ from the defaults."""
        defaults = asdict(Numerics())
        numerics = {k: v for k, v in asdict(self.numerics).items() if v != defaults[k]}
        out = {"scene": scene, "physical": asdict(self.physical)}
        if numerics:
            out["numerics"] = numerics
        return out


def case_from_mapping(data: dict) -> Case:
    """Validate a case mapping (without its ``scene`` key); errors name the key."""
    from simulator.scenes.config import ConfigError, from_mapping

    if not isinstance(data, dict):
        raise ConfigError(f"case: expected a mapping with 'physical' and 'numerics', got {data!r}")
    unknown = sorted(set(data) - {"physical", "numerics"})
    if unknown:
        raise ConfigError(f"unknown key {unknown[0]!r}; a case has the keys 'physical' and 'numerics'")
    if "physical" not in data:
        raise ConfigError("missing key 'physical' (eta_f, gamma_dot, sigma_s, density_ratio, ...)")
    physical = from_mapping(Physical, data["physical"], "physical.")
    numerics = from_mapping(Numerics, data.get("numerics") or {}, "numerics.")
    return Case(physical, numerics)


def write_case_file(case: Case, path) -> None:
    """Write the case file (YAML) atomically."""
    import yaml

    from simulator.io import write_text

    write_text(yaml.safe_dump(case.to_mapping(), sort_keys=False), path)
