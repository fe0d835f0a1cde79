"""Walls (equation of motion, flat frictionless wall, glued-layer checks) and preparation."""
import numpy as np
import pytest

from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.dem.integrate import advance, make_system
from simulator.dem.particles import BOTTOM, FREE, TOP, make_particles
from simulator.dem.prepare import agitation, compact, glued_layer, shear_cell
from simulator.diagnostics import packing, stress

from .systems import KN, RHO, D


def test_wall_falls_under_sigma_s_alone():
    # one grain far below: the wall feels only sigma_s; Verlet is exact for a constant force
    p = make_particles(np.array([[D, D]]), np.array([D / 2]), RHO)
    L, M, sig = 10 * D, 1.0, 50.0
    wall = wl.make_top_wall(wl.MODE_FLAT, 20 * D, mass_si=M, sigma_s_si=sig)
    s = make_system(p, ct.law_table(ct.PairLaw(KN)), L, wall=wall)
    n = 1000
    s = advance(s, n)
    t = n * s.dt_si
    assert s.wall.y < 19.9 * D  # it moved, and stayed clear of the grain
    assert s.wall.y == pytest.approx(20 * D - 0.5 * sig * L / M * t * t, rel=1e-12)


def test_rough_wall_feels_the_external_force_on_its_glued_grains():
    # An immersed rough wall is pushed by the fluid on its glued grains (walls eq.): with an
    # external force on them that exceeds sigma_s L, the wall rises at (F - sigma_s L) / M.
    L, M, sig = 10 * D, 1.0, 50.0
    p = make_particles(np.array([[D, D], [2 * D, 19.5 * D], [5 * D, 19.5 * D]]),
                       np.array([D / 2] * 3), RHO, kind=np.array([FREE, TOP, TOP]))
    wall = wl.make_top_wall(wl.MODE_ROUGH, 20 * D, mass_si=M, sigma_s_si=sig)
    s = make_system(p, ct.law_table(ct.PairLaw(KN)), L, wall=wall)
    f_ext = 3.0 * sig * L  # shared by the two glued grains
    s.particles.ext_force[p.kind == TOP, 1] = f_ext / 2
    n = 1000
    s = advance(s, n)
    t = n * s.dt_si
    assert s.wall.y == pytest.approx(20 * D + 0.5 * (f_ext - sig * L) / M * t * t, rel=1e-12)


def test_flat_wall_is_frictionless_and_balances_forces():
    L = 10 * D
    p = make_particles(np.array([[L / 2, 2 * D - 0.49 * D]]), np.array([D / 2]), RHO,
                       vel=np.array([[0.5, 0.0]]))
    law = ct.law_table(ct.PairLaw(KN, 0.5, 0.4), plane=ct.PairLaw(KN, 0.5, 0.0))
    wall = wl.make_top_wall(wl.MODE_FLAT, 2 * D, mass_si=1.0, sigma_s_si=0.0)
    s = make_system(p, law, L, wall=wall)
    assert p.force[0, 1] == pytest.approx(-KN * 0.01 * D)  # pushed down by kn * overlap
    assert p.force[0, 0] == 0.0 and p.torque[0] == 0.0     # mu = 0 with the top wall
    assert s.wall.state[wl.FY] == pytest.approx(-p.force[0, 1])
    # with friction the same contact drags the grain backwards
    law2 = ct.law_table(ct.PairLaw(KN, 0.5, 0.4))
    p2 = make_particles(p.pos, p.radius, RHO, vel=np.array([[0.5, 0.0]]))
    make_system(p2, law2, L, wall=wl.make_top_wall(wl.MODE_FLAT, 2 * D, mass_si=1.0))
    assert p2.force[0, 0] < 0


def test_overlapping_glued_grains_refused():
    pos = np.array([[D, D / 2], [1.8 * D, D / 2], [4 * D, D]])
    p = make_particles(pos, np.full(3, D / 2), RHO, kind=np.array([BOTTOM, BOTTOM, FREE]))
    with pytest.raises(ValueError, match=r"glued grains 0 and 1 of the bottom wall overlap"):
        make_system(p, ct.law_table(ct.PairLaw(KN)), 10 * D)


def test_glued_layer_has_no_overlap_and_no_leak():
    rng = np.random.default_rng(0)
    layer = glued_layer(40 * D, D, 0.0, BOTTOM, rng)
    x = np.sort(layer.pos[:, 0])
    r = layer.radius[np.argsort(layer.pos[:, 0])]
    gaps = np.diff(np.r_[x, x[0] + 40 * D]) - (r + np.roll(r, -1))
    assert gaps.min() >= -1e-15
    assert gaps.max() < 0.6 / 0.8 * D * 0.99  # narrower than the smallest grain (0.75 d)


def test_preparation_is_reproducible_and_at_rest_under_sigma_s():
    law = ct.law_table(ct.PairLaw(1e5, 0.5, 0.4))
    runs = []
    for _ in range(2):
        cell = shear_cell(120, 10 * D, D, RHO, law, 100.0, np.random.default_rng(7))
        s, steps = compact(cell)
        runs.append((s, steps))
    (s, steps), (s2, steps2) = runs
    assert steps == steps2
    np.testing.assert_array_equal(s.particles.pos, s2.particles.pos)
    assert agitation(s, RHO, 100.0) < 1e-4
    # at rest the wall carries sigma_s (its equation of motion with zero acceleration) ...
    assert s.wall.state[wl.FY] / s.length_x == pytest.approx(100.0, rel=0.02)
    # ... and so does the packing: contact sigma_yy in the middle band ~ sigma_s. 10 %: one
    # snapshot of a 120-grain packing (force-chain scatter), compaction not fully relaxed
    yb, yt = packing.wall_surfaces(s.particles, s.wall.y, rough_top=True)
    cv = packing.ControlVolume(yb + 2 * D, yt - 2 * D, s.length_x)
    c = ct.contact_list(s.particles, s.neighbours, s.law, s.length_x)
    assert stress.contact_stress(c, s.particles, cv)[1, 1] == pytest.approx(100.0, rel=0.1)
