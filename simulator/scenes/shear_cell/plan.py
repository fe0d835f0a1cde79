"""From a case to a built shear cell: the lattice, the floor, the column and its start, the model.

Polydisperse disks on a rough bottom wall of glued grains, compacted dry under sigma_s by the
top wall, then immersed in a fluid that fills a larger domain (``setup.fluid_height_ratio``
times the column) of constant volume, periodic in x, no gravity (paper, Sec. II). With
``setup.start: eq3`` the compacted column is first stretched to the Phi of eq. (3) at the
imposed control values (:func:`start_phi`), so that a viscous bed need not draw in the fluid of
its whole dilation through the bed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from simulator import rheology, units
from simulator.coupling import light
from simulator.coupling import step as coupled
from simulator.dem import contacts as ct
from simulator.dem import neighbours as nb
from simulator.dem import walls as wl
from simulator.dem.integrate import DEMSystem
from simulator.dem.particles import TOP
from simulator.dem.prepare import compact, shear_cell
from simulator.diagnostics import granular, packing
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.solver import Fluid, FluidState
from simulator.scenes.shear_cell.boundaries import CouetteDrive, DrainedFloor
from simulator.scenes.shear_cell.settings import Case, Drain, Drive, Start

#: How far past the wall layers' speed gamma_dot h/2 the solids are planned for, in grain
#: diameters: the fastest solid is taken at gamma_dot (h/2 + SOLID_SPEED_MARGIN_D d). The free
#: grains outrun the walls (velocity fluctuations ~ gamma_dot d, the top wall's vertical motion)
#: by an excess that is additive in d rather than proportional to h: 2.7 to 10.2 d gamma_dot in
#: the stability study's cells and on taller ones (docs/records/solid-speed-margin.md). Planned
#: for the walls alone, the 60-grain cell of tests/studies/test_stability.py is stopped by the
#: density guard; with the margin it runs inside the bounds. At the campaign's fluid Mach 0.03
#: the fluid bound binds first, so it costs nothing there.
SOLID_SPEED_MARGIN_D = 10.0
#: relative tolerance on the control volume's Phi after :func:`stretch_column`
STRETCH_TOL = 1e-3


@dataclass(frozen=True)
class Cell:
    """Everything built from a case: the coupled model, its state, the drive and the numbers."""

    case: Case
    coupling: coupled.Coupling
    state: coupled.CoupledState
    drive: CouetteDrive
    lattice: units.FluidLattice
    shape: tuple[int, int]
    steps_per_sample: int
    n_samples: int  # the most samples (max_strain); the run stops earlier once steady
    planned_samples: int  # ramp + transient + averaging: the steady test starts here
    compaction_steps: int
    n_slices: int  # slices of the control volume for the velocity profile (about one d each)
    floor: DrainedFloor | None  # drain: both


def lattice_width(case: Case) -> int:
    """Nodes along x: the cell length in lattice spacings (the DEM cell is exactly this wide)."""
    return max(int(round(case.setup.length_x_d * case.resolution.d_over_dx)), 4)


def estimated_column_height(case: Case, phi: float = 0.8) -> float:
    """Column height before compaction is known: grains at Phi plus the two wall layers."""
    ph, su = case.physical, case.setup
    area = su.n_grains * math.pi * ph.d_mean**2 / 4 * 1.02  # polydisperse: <d^2> ~ 1.02 d^2
    return area / (phi * su.length_x_d * ph.d_mean) + 2.0 * ph.d_mean


def floor_height(case: Case) -> float:
    """Height of the glued bottom layer's base above the box floor [m]: 0 with ``drain: top``
    (the paper's); with ``drain: both`` the clear fluid above the column, (fluid_height_ratio -
    1) times its estimated height, is put below it too and held at the clear fluid's pressure
    (:class:`DrainedFloor`), so that a dilating bed draws fluid in through both faces: half
    the drainage path (a consolidation time scales like its square)."""
    if case.setup.drain is Drain.TOP:
        return 0.0
    return (case.setup.fluid_height_ratio - 1.0) * estimated_column_height(case)


def start_phi(case: Case) -> float | None:
    """The packing fraction the shear starts from with ``start: eq3``, else None: eq. (3),
    Phi_0 = Phi_c / (1 + a Im_0), at Im_0 of eq. (1) from the imposed values, I_0 = gamma_dot d
    (rho_s / sigma_s)^(1/2) and Iv_0 = eta_f gamma_dot / sigma_s, with the set-up's constants
    ``start_phi_c``, ``start_a``, ``start_alpha_v`` (inputs, not results).

    The start leaves a memory over a run's length: where along the curve a slowly draining
    viscous case lands depends on it (docs/records/start-state.md), and ``pore_pressure`` and
    ``sigma_n`` in the outputs say how far a case is from drained."""
    ph, su = case.physical, case.setup
    if su.start is not Start.EQ3:
        return None
    i0 = rheology.inertial_number(ph.gamma_dot, ph.sigma_s, ph.d_mean, ph.rho_s)
    iv0 = rheology.viscous_number(ph.gamma_dot, ph.sigma_s, ph.eta_f)
    im0 = rheology.visco_inertial_number(i0, iv0, su.start_alpha_v)
    return float(rheology.phi_of_Im(im0, su.start_phi_c, su.start_a))


def planned_column_height(case: Case) -> float:
    """The column height :func:`build` and ``check`` plan the lattice for before the compaction:
    :func:`estimated_column_height` at Phi 0.8, or at the start Phi of ``start: eq3`` where that
    is lower (a stretched column is taller, so its fluid moves faster)."""
    return estimated_column_height(case, min(0.8, start_phi(case) or 0.8))


def plan_lattice(case: Case, column_height_si: float) -> tuple[units.FluidLattice, int, int, float]:
    """(fluid lattice, ny, nx, fluid height) for a column of the given height (from the base of
    the bottom layer to the top wall) standing at :func:`floor_height`; refuses a case outside
    the stability window or with grains too light for the explicit coupling
    (StabilityError names the bound and the fix).

    Fastest fluid: the farther end of the domain from the column's mid-height y_ref, where
    the velocity vanishes; fastest solid: the wall layers' gamma_dot h/2 plus
    :data:`SOLID_SPEED_MARGIN_D` d gamma_dot (the free grains outrun the walls)."""
    ph, res = case.physical, case.resolution
    light.refuse_light_grains(ph.density_ratio, res.virtual_mass, "physical.density_ratio",
                              "resolution.virtual_mass")
    dx = ph.d_mean / res.d_over_dx
    nx = lattice_width(case)
    floor = floor_height(case)
    ny = int(math.ceil((floor + case.setup.fluid_height_ratio * column_height_si) / dx))
    height = ny * dx
    y_ref = floor + 0.5 * column_height_si
    half = 0.5 * column_height_si
    lat = units.fluid_lattice(d_si=ph.d_mean, d_over_dx=res.d_over_dx, nu_si=ph.nu_f,
                              rho_si=ph.rho_f, u_max_si=ph.gamma_dot * max(height - y_ref, y_ref),
                              gamma_dot_si=ph.gamma_dot,
                              u_solid_max_si=ph.gamma_dot * (half + SOLID_SPEED_MARGIN_D * ph.d_mean),
                              stress_si=ph.sigma_s, window=res.window)
    return lat, ny, nx, height


def stretch_column(dem: DEMSystem, y_bottom: float, case: Case, target_phi: float) -> DEMSystem:
    """The compacted column stretched upwards, affinely, so that the control volume holds
    ``target_phi`` within STRETCH_TOL (no change where the compacted packing is already that
    loose): free grains y -> y_bottom + (y - y_bottom) F, the top wall and its glued grains
    lifted with the column's top, every grain at rest. The control volume's edges lie a fixed
    number of diameters from the walls and do not stretch with the grains, so F is found by
    iteration, F <- F Phi(F) / target_phi from F = 1 (at most 8 times; F >= 1 throughout, so
    that stretching only opens contacts). The neighbour list is rebuilt (the springs of the
    pairs kept carry over)."""
    p = dem.particles
    free, top = p.free, p.kind == TOP
    y_free, y_top, y_wall = p.pos[free, 1].copy(), p.pos[top, 1].copy(), dem.wall.y
    layers = case.run.excluded_layers

    def phi_at(factor: float) -> float:
        lift = (factor - 1.0) * (y_wall - y_bottom)
        p.pos[free, 1] = y_bottom + (y_free - y_bottom) * factor
        p.pos[top, 1] = y_top + lift
        dem.wall.state[wl.Y] = y_wall + lift
        return packing.packing_fraction(p, granular.control_volume(dem, case.physical.d_mean, layers))

    factor = 1.0
    for _ in range(8):
        phi = phi_at(factor)
        if abs(phi / target_phi - 1.0) < STRETCH_TOL or (factor == 1.0 and phi < target_phi):
            break
        factor = max(1.0, factor * phi / target_phi)
    else:
        phi_at(factor)
    p.vel[free] = 0.0
    p.omega[free] = 0.0
    dem.wall.state[wl.VY] = 0.0
    return replace(dem, neighbours=nb.rebuild(dem.neighbours, p, dem.length_x, dem.law))


def contact_laws(case: Case) -> np.ndarray:
    """The law table: the material's pair law between grains and with the glued wall grains;
    the flat top wall of the ``fluid_boundary`` drive is frictionless with the grains (paper)."""
    m = case.material
    kn = m.stiffness_ratio * case.physical.sigma_s
    return ct.law_table(ct.PairLaw(kn, m.restitution, m.mu_s, m.zeta_t, m.kt_ratio),
                        plane=ct.PairLaw(kn, m.restitution, 0.0, m.zeta_t, m.kt_ratio))


def build(case: Case, progress=None) -> Cell:
    """Compact (and stretch) the column, plan the lattice on its height, couple fluid and grains."""
    ph, res, run, su = case.physical, case.resolution, case.run, case.setup
    phi0 = start_phi(case)
    plan_lattice(case, planned_column_height(case))  # refuse before the costly compaction
    rng = np.random.default_rng(su.seed)
    law = contact_laws(case)
    length_x = lattice_width(case) * ph.d_mean / res.d_over_dx
    top = wl.MODE_ROUGH if su.drive is Drive.ROUGH_TOP else wl.MODE_FLAT
    floor = floor_height(case)
    cell = shear_cell(su.n_grains, length_x, ph.d_mean, ph.rho_s, law, ph.sigma_s, rng, top=top,
                      y_base=floor)
    dem, compaction_steps = compact(cell)
    if phi0 is not None:
        dem = stretch_column(dem, cell.y_bottom, case, phi0)
    column = float(dem.wall.y) - floor
    lat, ny, nx, height = plan_lattice(case, column)
    if progress:
        progress(f"shear_cell {case.key}: {su.n_grains} grains, lattice {nx} x {ny}, tau = "
                 f"{lat.tau:.4f}, Ma = {lat.mach:.3f}, dt = {lat.units.dt_si:.3e} s"
                 + ("" if phi0 is None else f", start stretched to Phi = {phi0:.4f} (eq. 3)"))
    rates = Relaxation.mrt(lat.tau, s_e=res.bulk_rate, s_eps=res.bulk_rate)
    fluid = Fluid(rates, make_boundaries("walls"))
    c, s = coupled.build(fluid, FluidState.uniform(ny, nx), lat.units, dem.particles, law,
                         gap_lu=res.gap_lu, wall=dem.wall, virtual_mass=res.virtual_mass,
                         boundary=res.boundary.value)
    drive = CouetteDrive(ph.gamma_dot, height, run.ramp_strain, floor + 0.5 * column, floor)
    steps_per_sample = max(1, int(round(run.sample_strain / (ph.gamma_dot * lat.units.dt_si))))
    planned = max(1, int(math.ceil(run.planned_strain / run.sample_strain)))
    n_samples = max(planned, int(math.ceil(run.max_strain / run.sample_strain)))
    cv = granular.control_volume(s.dem, ph.d_mean, run.excluded_layers)
    n_slices = max(int(round((cv.y1 - cv.y0) / ph.d_mean)), 3)
    drained = DrainedFloor(max(1, int(floor / lat.units.dx_si))) if su.drain is Drain.BOTH else None
    return Cell(case, c, s, drive, lat, (ny, nx), steps_per_sample, n_samples, planned,
                compaction_steps, n_slices, drained)
