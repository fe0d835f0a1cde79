"""The box scene's file format: its keys, their defaults and the refusals that name them.

A scene file (``scene: box``) is one :class:`Config`; its grains, one by one, are :class:`Grain`
mappings. Everything a value alone can get wrong is refused here, before anything is built:
:mod:`simulator.scenes.box` then builds and runs the scene.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from simulator.config import described, from_mapping
from simulator.coupling.boundary import is_interpolated
from simulator.coupling.mapping import GAP_MIN_LU

MOTIONS = ("free", "fixed", "prescribed")
#: the default gap between contact and hydrodynamic radius of a box scene: one node, the
#: paper's "at least one fluid node" between touching grains
GAP_LU = 1.0

@dataclass(frozen=True)
class Grain:
    """One disk: centre, radius, density and how it moves."""

    x: float = described(None, "centre x [m] (0 <= x < nx dx)")
    y: float = described(None, "centre y [m]")
    radius: float = described(None, "contact radius [m]")
    density: float = described(None, "grain density [kg m-3]")
    motion: str = described("free", "free, fixed, or prescribed (moves at vx, vy, omega for ever)")
    vx: float = described(0.0, "initial (free) or imposed (prescribed) velocity x [m s-1]")
    vy: float = described(0.0, "initial or imposed velocity y [m s-1]")
    omega: float = described(0.0, "initial or imposed angular velocity [s-1]")

    def __post_init__(self):
        for key in ("x", "y", "radius", "density"):
            if getattr(self, key) is None:
                raise ValueError(f"key {key!r} is required")
        for key in ("radius", "density"):
            if not getattr(self, key) > 0:
                raise ValueError(f"key {key!r} must be > 0 (got {getattr(self, key)})")
        if self.motion not in MOTIONS:
            raise ValueError(f"key 'motion' = {self.motion!r} must be one of {MOTIONS}")
        if self.motion == "fixed" and (self.vx or self.vy or self.omega):
            raise ValueError("a fixed grain has no velocity: use motion: prescribed")


@dataclass(frozen=True)
class Config:
    """A periodic-x box of fluid and/or grains."""

    nx: int = described(64, "lattice nodes along x (periodic); the box is nx dx long")
    ny: int = described(64, "lattice nodes along y; the box is ny dx high")
    dx: float = described(1e-4, "lattice spacing [m]")
    y: str = described("periodic", "y boundary: 'periodic' or 'walls' (bounce-back at y = 0, ny dx)")
    wall_velocity_bottom: float = described(0.0, "bottom wall velocity along x [m s-1] (walls)")
    wall_velocity_top: float = described(0.0, "top wall velocity along x [m s-1] (walls)")
    fluid: bool = described(True, "false: grains only (no lattice)")
    rho_f: float = described(1000.0, "fluid density [kg m-3]")
    nu: float = described(1e-6, "kinematic viscosity [m2 s-1]")
    tau: float | None = described(None, "relaxation time (lattice units); sets dt = (tau-1/2) dx^2/(3 nu)")
    u_max: float | None = described(None, "fastest fluid speed [m s-1] expected (walls and grain "
                             "speeds are added): Mach check, and dt when tau is not given")
    body_force: list[float] = described((0.0, 0.0), "acceleration of the fluid [m s-2] (x, y)")
    gravity: list[float] = described((0.0, 0.0), "gravity on the grains [m s-2]; with a fluid they feel "
                              "(rho_s - rho_f) V g (no hydrostatic gradient is simulated)")
    grains: list[dict] = described((), "grains, one mapping each (keys of Grain)")
    kn: float = described(1e3, "normal contact stiffness [N m-2]")
    restitution: float = described(0.5, "normal restitution coefficient")
    mu: float = described(0.4, "grain-grain friction coefficient")
    gap_lu: float = described(GAP_LU, "contact radius minus hydrodynamic radius [lattice nodes]")
    boundary: str = described("bounce_back", "grains' boundary in the fluid: bounce_back (halfway "
                              "rule, the disk as a staircase of nodes) or interpolated (linear "
                              "interpolation to the exact circle of radius r_h, Ginzburg & "
                              "d'Humieres 2003)")
    average: bool = described(True, "hold the hydrodynamic force averaged over two lattice steps")
    virtual_mass: float = described(0.0, "virtual-mass coefficient C_V (0: off)")
    duration: float = described(0.1, "simulated time [s]")
    sample_every: float = described(0.01, "time between samples [s]")
    snapshot_every: float | None = described(None, "time between fluid snapshots [s] (none: no snapshots)")
    case: str = described("box", "case name written to the outputs")

    def __post_init__(self):
        for key in ("dx", "rho_f", "nu", "kn", "duration", "sample_every"):
            if not getattr(self, key) > 0:
                raise ValueError(f"key {key!r} must be > 0 (got {getattr(self, key)})")
        for key in ("nx", "ny"):
            if getattr(self, key) < 2:
                raise ValueError(f"key {key!r} must be >= 2 nodes (got {getattr(self, key)})")
        if self.y not in ("periodic", "walls"):
            raise ValueError(f"key 'y' = {self.y!r} must be 'periodic' or 'walls'")
        if self.y == "periodic" and (self.wall_velocity_bottom or self.wall_velocity_top):
            raise ValueError("keys 'wall_velocity_*' need y: walls")
        for key in ("body_force", "gravity"):
            if len(getattr(self, key)) != 2:
                raise ValueError(f"key {key!r} must be two numbers (x, y)")
        if self.gap_lu < GAP_MIN_LU:
            raise ValueError(f"key 'gap_lu' = {self.gap_lu} leaves no fluid node between touching "
                             f"grains; use gap_lu >= sqrt(2)/2 = {GAP_MIN_LU:.4f} (default 1)")
        if self.snapshot_every is not None and not self.snapshot_every > 0:
            raise ValueError("key 'snapshot_every' must be > 0 (or null)")
        grains = tuple(g if isinstance(g, Grain) else from_mapping(Grain, g, f"grains[{k}].")
                       for k, g in enumerate(self.grains))
        object.__setattr__(self, "grains", grains)
        if not self.fluid and not grains:
            raise ValueError("nothing to simulate: set fluid: true or list grains")
        if self.fluid and self.tau is None and self.u_max is None:
            raise ValueError("give key 'tau' (lattice units) or key 'u_max' (SI) for the fluid")
        is_interpolated(self.boundary)  # refuses an unknown name, naming the key
        motions = {g.motion for g in grains}
        if "prescribed" in motions and "free" not in motions:
            raise ValueError("key 'grains': prescribed grains need at least one free grain: the "
                             "DEM step is set by the lightest free grain and the DEM refuses a "
                             "system without one (simulator.dem.integrate); make the grains "
                             "fixed for flow past grains at rest, or add a free grain")
        if self.fixed_bed and not self.fluid:
            raise ValueError("key 'grains': every grain is fixed and fluid is false: nothing "
                             "would move; set fluid: true for flow past them")
        self._check_geometry(grains)

    @property
    def fixed_bed(self) -> bool:
        """Grains, every one of them fixed: the fluid past them, no DEM."""
        return bool(self.grains) and all(g.motion == "fixed" for g in self.grains)

    def _check_geometry(self, grains):
        length, height = self.nx * self.dx, self.ny * self.dx
        for k, g in enumerate(grains):
            if not 0 <= g.x < length:
                raise ValueError(f"key 'grains[{k}].x' = {g.x} lies outside [0, nx dx = {length})")
            if not 0 <= g.y <= height:
                raise ValueError(f"key 'grains[{k}].y' = {g.y} lies outside [0, ny dx = {height}]")
            if self.y == "walls" and not g.radius <= g.y <= height - g.radius:
                raise ValueError(f"grains[{k}] overlaps a wall (y = {g.y}, radius {g.radius}, box "
                                 f"height {height}); move it to radius <= y <= {height - g.radius}")
        for i in range(len(grains)):
            for j in range(i + 1, len(grains)):
                a, b = grains[i], grains[j]
                dx = (b.x - a.x) - length * round((b.x - a.x) / length)
                if math.hypot(dx, b.y - a.y) < a.radius + b.radius:
                    raise ValueError(f"grains[{i}] and grains[{j}] overlap; move them at least "
                                     f"{a.radius + b.radius} m apart (centre to centre)")
