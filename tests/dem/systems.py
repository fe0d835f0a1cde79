"""Small DEM systems shared by the DEM tests."""
import numpy as np


from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.dem.integrate import make_system
from simulator.dem.particles import BOTTOM, FREE, TOP, make_particles

D = 2.5e-3
RHO = 2600.0
KN = 1e5  # N m-2: sigma_s ~ 100 Pa -> overlaps ~ 1e-3 d


def two_grains(restitution=0.5, mu_s=0.4, v0=0.01, radii=(D / 2, D / 2), length_x=20 * D,
               dt_fraction=None, **kw):
    """Two grains approaching head-on along x (no walls)."""
    x0 = length_x / 2
    gap = 0.2 * D
    pos = np.array([[x0 - radii[0] - gap / 2, 5 * D], [x0 + radii[1] + gap / 2, 5 * D]])
    p = make_particles(pos, np.array(radii), RHO, vel=np.array([[v0, 0.0], [-v0, 0.0]]))
    law = ct.law_table(ct.PairLaw(KN, restitution, mu_s))
    extra = {} if dt_fraction is None else {"dt_fraction": dt_fraction}
    return make_system(p, law, length_x, **extra, **kw)


def walled_box(n_cols=8, n_rows=6, restitution=0.5, mu_s=0.4, seed=0, v_scale=0.05,
               top_mode=wl.MODE_FIXED, **law_kw):
    """Free grains on a jittered lattice between a glued bottom and a glued top layer.

    top_mode = walls.MODE_FLAT replaces the glued top layer by a flat frictional wall just above
    the grains, confining at 100 Pa and sliding at 0.05 m/s (the flat-wall contact path)."""
    rng = np.random.default_rng(seed)
    L = n_cols * 1.3 * D
    xs = (np.arange(n_cols) + 0.5) * 1.3 * D
    free = [(x + rng.uniform(-0.1, 0.1) * D, (1.5 + 1.3 * r) * D + rng.uniform(-0.1, 0.1) * D)
            for r in range(n_rows) for x in xs]
    y_top = (1.5 + 1.3 * n_rows) * D
    bottom = [(x, 0.5 * D) for x in xs]
    top = [(x, y_top + 0.2 * D) for x in xs]
    pos = np.array(bottom + free + top)
    kind = np.array([BOTTOM] * n_cols + [FREE] * len(free) + [TOP] * n_cols)
    radius = np.where(kind == FREE, rng.uniform(0.375, 0.5, len(kind)) * D, 0.5 * D)
    vel = np.where((kind == FREE)[:, None], rng.normal(0, v_scale, (len(kind), 2)), 0.0)
    if top_mode == wl.MODE_FLAT:
        keep = kind != TOP
        pos, kind, radius, vel = pos[keep], kind[keep], radius[keep], vel[keep]
    p = make_particles(pos, radius, RHO, kind=kind, vel=vel)
    law = ct.law_table(ct.PairLaw(KN, restitution, mu_s, **law_kw))
    if top_mode == wl.MODE_FLAT:
        wall = wl.make_top_wall(wl.MODE_FLAT, y_top - 0.6 * D, mass_si=RHO * L * D,
                                sigma_s_si=100.0, vx_si=0.05)
    else:
        wall = wl.make_top_wall(top_mode, y_top)
    return make_system(p, law, L, wall=wall)


