"""What the shear cell measures with every sample, and the stability records beside it.

Every ``run.sample_strain``, in the control volume that leaves out ``run.excluded_layers`` grain
layers next to each wall: the granular diagnostics (:mod:`simulator.diagnostics.granular`), the
fluid's viscous shear stress and the pore pressure (:func:`fluid_measures`), the top-wall height,
and I, Iv, St from the measured gamma_dot and sigma_n (sigma_n is the measured contact normal
stress: sigma_s plus the lift correction sigma_L). The stability records (:data:`MONITOR`) are
taken with each sample, never per step; their extremes go to ``run.json``
(:func:`monitor_record`).
"""
from __future__ import annotations

import numpy as np

from simulator import rheology, units
from simulator.coupling import step as coupled
from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.diagnostics import granular, packing
from simulator.lbm import fields, monitor
from simulator.scenes.shear_cell.boundaries import clear_fluid_from
from simulator.scenes.shear_cell.plan import Cell

#: name -> (units, long_name) of the per-sample quantities beyond the granular ones
FLUID_QUANTITIES = {
    "sigma_fluid_xy": ("Pa", "fluid viscous shear stress in the control volume"),
    "Iv": ("1", "viscous number eta_f gamma_dot / sigma_n"),
    "St": ("1", "Stokes number I^2 / Iv"),
    "wall_height": ("m", "height of the top wall above the base of the bottom grain layer"),
    "pore_pressure": ("Pa", "mean fluid pressure in the control volume minus that of the clear "
                      "fluid above the top wall (suction of a dilating packing, < 0)"),
}
QUANTITIES = {**granular.QUANTITIES, **FLUID_QUANTITIES}
#: name -> (units, long_name) of the stability records taken with every sample
MONITOR = {
    "fluid_mass": ("1", "fluid mass, sum of rho over the fluid nodes (lattice units)"),
    "fluid_nodes": ("1", "number of fluid nodes (changes as grains cover and uncover nodes)"),
    "floor_inflow": ("1", "fluid mass the drained floor has moved from the clear fluid above "
                     "the column to the layer below it so far (drain: both; 0 otherwise), "
                     "lattice units"),
    "rho_dev_max": ("1", "largest |rho/rho_f - 1| over the fluid nodes"),
    "mach_fluid_max": ("1", "largest fluid Mach number |u|/c_s"),
    "mach_grain_max": ("1", "largest free-grain Mach number |U|/c_s"),
    "overlap_max_d": ("1", "largest contact overlap over the mean diameter"),
}


def fluid_measures(c: coupled.Coupling, s: coupled.CoupledState, cv: packing.ControlVolume,
                   clear_from_si: float) -> tuple[float, float]:
    """(mean viscous shear stress of the fluid nodes in the control volume, pore pressure) [Pa].

    Pore pressure: the mean fluid pressure c_s^2 rho in the control volume minus that of the
    clear fluid above ``clear_from_si`` (a diameter above the top wall). A packing that must
    dilate draws the fluid in through the bed; the suction that drives this Darcy flow loads
    the grain skeleton (sigma_n = sigma_s - pore pressure, about), so it stays ~0 only once
    the column has stopped dilating or compacting. NaN if no clear fluid is left above."""
    fi = fields.streamed(s.fluid.f, s.fluid.nx)  # the halo was filled by the last step
    _, sxy = fields.viscous_stress(fi, c.fluid.relaxation.s_nu)
    p = fields.pressure(fi)
    ny = fi.shape[1]
    y = (np.arange(ny) + 0.5) * c.units.dx_si
    mask = s.grains.mapping.fluid_mask()
    rows = cv.contains(y)
    above = y > clear_from_si
    inside = mask[rows]
    clear = mask[above]
    tau = float(c.units.stress_si(sxy[rows][inside].mean())) if inside.any() else float("nan")
    if inside.any() and clear.any():
        pore = float(c.units.stress_si(p[rows][inside].mean() - p[above][clear].mean()))
    else:
        pore = float("nan")
    return tau, pore


def sample(cell: Cell, c: coupled.Coupling, s: coupled.CoupledState) -> dict:
    """The measurements and the stability records (:func:`health`) of one snapshot."""
    ph, layers = cell.case.physical, cell.case.run.excluded_layers
    contacts = ct.contact_list(s.dem.particles, s.dem.neighbours, s.dem.law, s.dem.length_x)
    row = granular.sample(s.dem, ph.d_mean, ph.rho_s, layers, contacts)
    cv = granular.control_volume(s.dem, ph.d_mean, layers)
    row["profile_u"] = granular.profile_on_slices(s.dem, cv, cell.n_slices)
    row["sigma_fluid_xy"], row["pore_pressure"] = fluid_measures(
        c, s, cv, clear_fluid_from(s, ph.d_mean))
    row["Iv"] = float(rheology.viscous_number(row["gamma_dot"], row["sigma_n"], ph.eta_f))
    row["St"] = float(rheology.stokes_number(row["I"], row["Iv"]))
    row["wall_height"] = float(s.dem.wall.y) - cell.drive.y_floor_si
    row.update(health(cell, c, s, contacts))
    return row


def health(cell: Cell, c: coupled.Coupling, s: coupled.CoupledState,
           contacts: ct.ContactSet | None = None) -> dict:
    """The stability records of one snapshot (:data:`MONITOR` but ``floor_inflow``, which the
    run loop counts): one pass over the lattice and one over the contacts. Extremes between two
    samples are not seen; the guards of :func:`simulator.coupling.step.advance` still check
    every step (grains) and every 50 steps (fluid)."""
    mass, nodes, dev, mach = monitor.fluid_extremes(s.fluid.f, s.fluid.nx, s.grains.mapping.owner)
    p = s.dem.particles
    free = p.free
    _, vel, _ = coupled.lattice_view(c.units, p)
    speed = np.hypot(vel[free, 0], vel[free, 1]) / units.CS_LU
    if contacts is None:
        contacts = ct.contact_list(p, s.dem.neighbours, s.dem.law, s.dem.length_x)
    overlap = contacts.overlap.max() if contacts.n else 0.0
    if s.dem.wall.mode == wl.MODE_FLAT:  # the flat wall's contacts are not pairs
        overlap = max(overlap, float(np.max(p.pos[free, 1] + p.radius[free] - s.dem.wall.y,
                                            initial=0.0)))
    return dict(fluid_mass=mass, fluid_nodes=float(nodes), rho_dev_max=dev, mach_fluid_max=mach,
                mach_grain_max=float(speed.max()) if speed.size else 0.0,
                overlap_max_d=float(overlap) / cell.case.physical.d_mean)


def start_record(cell: Cell) -> dict:
    """What the run starts from: the stability records of the built state (:func:`health`) and
    the control volume's packing fraction when the shear starts (``phi_start``)."""
    ph, s = cell.case.physical, cell.state
    cv = granular.control_volume(s.dem, ph.d_mean, cell.case.run.excluded_layers)
    return dict(health(cell, cell.coupling, s), phi_start=packing.packing_fraction(s.dem.particles, cv))


def planned_solid_mach(cell: Cell) -> float:
    """Mach number of the glued wall layers at gamma_dot h/2 (the lattice is planned for
    gamma_dot (h/2 + SOLID_SPEED_MARGIN_D d) at :data:`simulator.units.SOLID_MACH_MAX`)."""
    u = cell.case.physical.gamma_dot * (cell.drive.y_ref_si - cell.drive.y_floor_si)
    return cell.lattice.units.velocity_lu(u) / units.CS_LU


def monitor_record(cell: Cell, start: dict, rows, shear_wall_s: float) -> dict:
    """Extremes of the stability records over the samples taken (run.json ``monitor``).

    Mass. The coupling conserves the fluid mass up to the lattice's fluctuating count of fluid
    nodes, M(t) = M(0) + rho_f (N(t) - N(0)) (:mod:`simulator.coupling.refill`): a grain that
    covers a node takes rho_f with it. The drift that count does not explain is what a leak
    or a density runaway would show, so mass_drift = [(M - N)_end - (M - N)_0] / M_0 and
    mass_drift_max = max over the samples of |(M - N) - (M - N)_0| / M_0, with M_0, N_0 of the
    built state (before the first step). time_per_strain = shearing wall time (build and
    compaction excluded) over the strain sheared."""
    m0 = start["fluid_mass"]
    excess = np.array([start["fluid_mass"] - start["fluid_nodes"]]
                      + [r["fluid_mass"] - r["fluid_nodes"] for r in rows])
    drift = (excess - excess[0]) / m0
    strain = rows[-1]["strain"] if rows else 0.0

    def top(name):  # NaN-propagating maximum: a NaN record must show
        values = np.array([start[name]] + [r[name] for r in rows])
        return float(np.nan if np.isnan(values).any() else values.max())

    return dict(mass_drift=float(drift[-1]), mass_drift_max=float(np.abs(drift).max()),
                floor_inflow=float(rows[-1]["floor_inflow"]) / m0 if rows else 0.0,
                **{name: top(name) for name in MONITOR
                   if name not in ("fluid_mass", "fluid_nodes", "floor_inflow")},
                mach_solid_planned=planned_solid_mach(cell), mach_fluid_planned=cell.lattice.mach,
                tau=cell.lattice.tau, strain=float(strain), samples=len(rows),
                time_per_strain=shear_wall_s / strain if strain > 0 else float("nan"))
