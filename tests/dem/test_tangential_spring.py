"""Tangential spring with contact history (Cundall & Strack 1979) on top of (A10).

Closed-form checks on one disk pressed on a fixed body (a large glued grain: the pair loop; a
flat wall: the plane loop), the kt = 0 regression against the pre-spring code, the carry-over of
the history across neighbour-list rebuilds, and the stability bound of the tangential mode.
"""
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from simulator.dem import contacts as ct
from simulator.dem import walls as wl
from simulator.dem.integrate import _step_map, advance, compute_forces, make_system, oscillator_bound, stable_dt
from simulator.dem.neighbours import carry_history, rebuild
from simulator.dem.particles import BOTTOM, make_particles
from simulator.dem.prepare import compact, shear_cell

from .systems import KN, RHO, D, walled_box

R_BIG = 1000 * D      # the fixed grain: nearly flat on the scale of the tangential motion
L = 4 * R_BIG
FN = 0.25             # N m-1: the load sigma_s d of the shear cell (100 Pa x 2.5 mm)
KT_RATIO = 0.5


def pressed_disk(partner, fn=FN, ft=0.0, v0=0.0, mu_s=0.4, restitution=0.5, zeta_t=1.0,
                 kt_ratio=KT_RATIO, lock_rotation=False, no_rolling=False):
    """A disk (d = D) pressed with fn on a fixed body ('grain': a glued grain of radius R_BIG
    below it; 'plane': a flat wall above it), loaded tangentially with ft at its centre and
    launched along x at v0, starting at the equilibrium overlap fn/kn. no_rolling: spin it so
    that its angular momentum about the contact is zero (only the slip mode is excited, the
    slip speed is 3 v0).

    Returns (system, index of the disk)."""
    h0 = fn / KN
    law = ct.law_table(ct.PairLaw(KN, restitution, mu_s, zeta_t, kt_ratio))
    if partner == "grain":
        pos = np.array([[L / 2, 0.0], [L / 2, R_BIG + D / 2 - h0]])
        p = make_particles(pos, np.array([R_BIG, D / 2]), RHO, kind=np.array([BOTTOM, 0]),
                           vel=np.array([[0.0, 0.0], [v0, 0.0]]))
        i, load = 1, (ft, -fn)
        wall = None
    else:
        pos = np.array([[L / 2, 5 * D]])
        p = make_particles(pos, np.array([D / 2]), RHO, vel=np.array([[v0, 0.0]]))
        i, load = 0, (ft, fn)
        # a wall of (practically) infinite mass: it does not move under the contact force
        wall = wl.make_top_wall(wl.MODE_FLAT, 5 * D + D / 2 - h0, mass_si=1e30)
    p.ext_force[i] = load
    if no_rolling:
        p.omega[i] = (2 if partner == "grain" else -2) * v0 / (D / 2)
    if lock_rotation:
        p.inv_inertia[i] = 0.0  # a disk that cannot roll: the load is carried by friction alone
    s = make_system(p, law, L, wall=wall)
    return s, i


def spring(s, i):
    """(elongation, tangential force, normal force) of the disk's one contact."""
    if s.wall.mode == wl.MODE_FLAT:
        xi = s.wall.xi[i]
        h = s.particles.radius[i] - (s.wall.y - s.particles.pos[i, 1])
    else:
        xi = s.neighbours.xi[0]
        c = ct.contact_list(s.particles, s.neighbours, s.law, s.length_x)
        h = c.overlap[0]
    return xi, KT_RATIO * KN * xi, KN * h


def mechanical_energy(s, i, fn):
    """Kinetic + normal and tangential spring energy + potential of the constant load."""
    p = s.particles
    xi, _, _ = spring(s, i)
    if s.wall.mode == wl.MODE_FLAT:
        h = p.radius[i] - (s.wall.y - p.pos[i, 1])
        u_load = -fn * p.pos[i, 1]
    else:
        h = p.radius.sum() - np.hypot(*(p.pos[i] - p.pos[0]))
        u_load = fn * p.pos[i, 1]
    ke = 0.5 * p.mass[i] * np.sum(p.vel[i] ** 2) + 0.5 * p.inertia[i] * p.omega[i] ** 2
    return ke + 0.5 * KN * max(h, 0.0) ** 2 + 0.5 * s.law[0, 1, ct.KT] * xi ** 2 + u_load


@pytest.mark.parametrize("partner", ["grain", "plane"])
def test_static_friction_holds_below_the_coulomb_limit(partner):
    ft = 0.5 * 0.4 * FN
    s, i = pressed_disk(partner, ft=ft, lock_rotation=True)
    x0 = s.particles.pos[i, 0]
    s = advance(s, 5000)                       # ~100 contact times: the transient has decayed
    x1 = s.particles.pos[i, 0]
    xi, f_spring, fn = spring(s, i)
    kt = KT_RATIO * KN
    # it sticks: displaced by the spring elongation ft/kt, which is below mu_s fn / kt ...
    assert x1 - x0 == pytest.approx(ft / kt, rel=1e-3)
    assert 0 < x1 - x0 < 0.4 * FN / kt
    assert abs(f_spring) == pytest.approx(ft, rel=1e-3) and abs(f_spring) < 0.4 * fn
    # ... and stays: no creep over 2e4 more steps (the regularized law A10 creeps, below)
    s = advance(s, 20000)
    assert abs(s.particles.pos[i, 0] - x1) < 1e-6 * (x1 - x0)
    assert abs(s.particles.vel[i, 0]) < 1e-9


def test_without_spring_the_same_load_creeps():
    # the failure the spring fixes: with (A10) a load below mu_s fn is held only by the viscous
    # force gamma_t v_t, so the contact slips steadily at v_t = ft / gamma_t
    ft = 0.5 * 0.4 * FN
    s, i = pressed_disk("plane", ft=ft, lock_rotation=True, kt_ratio=0.0)
    s = advance(s, 5000)
    m = s.particles.mass[i]
    gamma_t = 2 * 1.0 * math.sqrt(KN * m)
    assert s.particles.vel[i, 0] == pytest.approx(ft / gamma_t, rel=1e-3)


@pytest.mark.parametrize("partner", ["grain", "plane"])
def test_load_above_the_limit_slides_at_mu_s_fn(partner):
    ft = 1.5 * 0.4 * FN
    s, i = pressed_disk(partner, ft=ft, lock_rotation=True)
    m = s.particles.mass[i]
    s = advance(s, 500)
    t0, v0 = s.time, s.particles.vel[i, 0]
    s = advance(s, 500)
    accel = (s.particles.vel[i, 0] - v0) / (s.time - t0)
    xi, f_spring, fn = spring(s, i)
    # sliding: the contact transmits the Coulomb force, the spring is held at its limit
    assert accel == pytest.approx((ft - 0.4 * FN) / m, rel=2e-3)
    # (1e-4: the limit is mu_s times the fn of the step, whose small damping part fn = kn h lacks)
    assert abs(f_spring) == pytest.approx(0.4 * fn, rel=1e-4)
    assert s.particles.pos[i, 0] - L / 2 > 100 * 0.4 * FN / (KT_RATIO * KN)


@pytest.mark.parametrize("partner", ["grain", "plane"])
def test_elastic_tangential_oscillation_conserves_energy(partner):
    # e = 1, gamma_t = 0 and mu_s large: a disk launched in the slip mode oscillates on its
    # tangential spring (m_t = m/3) without sliding; Verlet keeps the energy to O((omega_t dt)^2)
    kt = KT_RATIO * KN
    m = RHO * math.pi * D**2 / 4
    w_t = math.sqrt(3 * kt / m)
    v0 = 0.2 * (10 * FN / kt) * w_t / 3             # spring force up to 20 % of the slide limit
    s, i = pressed_disk(partner, v0=v0, mu_s=10.0, restitution=1.0, zeta_t=0.0, no_rolling=True)
    e0 = mechanical_energy(s, i, FN)
    e_osc = e0 - mechanical_energy(pressed_disk(partner, mu_s=10.0, restitution=1.0,
                                                zeta_t=0.0)[0], i, FN)
    assert e_osc == pytest.approx(0.5 * m * v0**2 + 0.5 * s.particles.inertia[i]
                                  * s.particles.omega[i] ** 2)
    drift, xis = [], []
    for _ in range(100):
        s = advance(s, 100)
        drift.append(mechanical_energy(s, i, FN) - e0)
        xis.append(spring(s, i)[0])
    # it oscillates, with the amplitude 3 v0 / omega_t of the slip mode, and never slides
    assert max(np.abs(xis)) == pytest.approx(3 * v0 / w_t, rel=0.02)
    assert max(np.abs(xis)) * kt < 0.25 * 10 * FN
    # 1e4 steps, ~100 tangential periods. Verlet conserves a shadow energy: the energy itself
    # swings with the phase by (omega_t dt)^2 / 4 of the oscillation energy (1.6e-3 here) and
    # does not drift
    bound = (w_t * s.dt_si) ** 2 / 4
    assert max(np.abs(drift)) <= 1.1 * bound * e_osc
    assert abs(np.mean(drift[-30:]) - np.mean(drift[:30])) <= 0.05 * bound * e_osc


@pytest.mark.parametrize("partner", ["grain", "plane"])
def test_sliding_dissipates_until_rolling(partner):
    # a disk launched sliding (omega = 0) at v0, e = 1, gamma_t = 0: friction alone brings it to
    # rolling at 2 v0 / 3 (angular momentum about the contact), dissipating m v0^2 / 6 of its
    # kinetic energy, less the elastic energy the spring keeps (<= (mu_s fn)^2 / (2 kt))
    v0 = 0.1
    s, i = pressed_disk(partner, v0=v0, restitution=1.0, zeta_t=0.0)
    m = s.particles.mass[i]
    e = [mechanical_energy(s, i, FN)]
    for _ in range(60):                                 # the slide lasts ~190 steps
        s = advance(s, 10)
        e.append(mechanical_energy(s, i, FN))
    e = np.array(e)
    scale = m * v0**2 / 6
    kt = KT_RATIO * KN
    e_spring = (0.4 * FN) ** 2 / (2 * kt)
    w_t = math.sqrt(3 * kt / m)
    # never gains energy, beyond the Verlet swing of the elastic oscillation left once it sticks
    assert np.all(np.diff(e) < (w_t * s.dt_si) ** 2 / 4 * e_spring)
    assert e[0] - e[20] > 0.1 * scale                  # while sliding it loses energy steadily
    loss = e[0] - e[-1]
    assert scale - 1.01 * e_spring <= loss <= scale * 1.001
    # angular momentum about the contact point (friction acts there, the load through the
    # centre): conserved, so the disk rolls at 2 v0 / 3 (1 %: the mean over 2.5 periods of the
    # spring's oscillation, of amplitude ~3 % of v, is biased by up to ~1 %). On the big grain
    # the load's lever arm about the contact grows as the disk rolls off the top (1e-3).
    h0 = FN / KN
    if partner == "plane":
        l0 = m * (D / 2 - h0) * v0            # L = I omega + m (r - h) v_x, contact above
        def l_contact(s):
            p = s.particles
            return p.inertia[i] * p.omega[i] + m * (s.wall.y - p.pos[i, 1]) * p.vel[i, 0]
    else:
        l0 = -m * (D / 2 - h0 / 2) * v0       # L = I omega - m (r - h/2) v_x, contact below
        def l_contact(s):
            p = s.particles
            lever = p.radius[i] - 0.5 * spring(s, i)[2] / KN
            return p.inertia[i] * p.omega[i] - m * lever * p.vel[i, 0]
    v_roll = []
    for _ in range(100):
        s = advance(s, 2)
        v_roll.append(s.particles.vel[i, 0])
    assert l_contact(s) == pytest.approx(l0, rel=1e-6 if partner == "plane" else 1e-3)
    assert np.mean(v_roll) == pytest.approx(2 * v0 / 3, rel=1e-2)
    assert np.ptp(e[-20:]) < 1e-3 * scale              # conserved once it sticks


@pytest.mark.parametrize("top_mode", [wl.MODE_FIXED, wl.MODE_FLAT])
def test_kt_zero_reproduces_the_code_before_the_spring(top_mode):
    # reference recorded by the code of commit f19d62c (law A10 only) on this platform: bitwise
    # equal here; the tolerance leaves room for round-off on another build
    name = "plane" if top_mode == wl.MODE_FLAT else "pair"
    ref = np.load(Path(__file__).parent / "data" / "a10_reference.npz")
    s = walled_box(v_scale=0.2, top_mode=top_mode, kt_ratio=0.0)
    s = advance(s, 2000)
    p = s.particles
    for k in ("pos", "vel", "omega", "force", "torque"):
        want = ref[f"{name}_{k}"]
        np.testing.assert_allclose(getattr(p, k), want, rtol=0,
                                   atol=1e-10 * np.abs(want).max(), err_msg=k)
    np.testing.assert_allclose(s.wall.state, ref[f"{name}_wall"], rtol=1e-10, atol=1e-14)


def test_carry_history_matches_pairs_by_identity():
    old = np.array([[0, 3], [0, 1], [2, 5], [1, 4], [4, 5]])
    old_xi = np.array([1.0, 0.0, -2.0, 3.0, 4.0])
    new = np.array([[1, 4], [2, 5], [0, 3], [3, 5], [4, 5], [0, 1], [2, 3]])
    xi = np.full(len(new), np.nan)
    carry_history(old, old_xi, len(old), new, len(new), xi, 6)
    np.testing.assert_array_equal(xi, [3.0, -2.0, 1.0, 0.0, 4.0, 0.0, 0.0])


def _springs(s):
    nl = s.neighbours
    return {(int(i), int(j)): x for (i, j), x in zip(nl.pairs[:nl.n_pairs], nl.xi[:nl.n_pairs])
            if x != 0.0}


@pytest.fixture(scope="module")
def loaded_packing():
    law = ct.law_table(ct.PairLaw(KN, 0.5, 0.4, 1.0))
    cell = shear_cell(120, 10 * D, D, RHO, law, 100.0, np.random.default_rng(7))
    s, _ = compact(cell)
    s.wall.set_velocity_x(0.02)   # shear it a little: most contacts stick with loaded springs
    return advance(s, 2000)


def _twin(s, **nl_changes):
    p = s.particles.copy()
    nl = s.neighbours
    arrays = dict(pairs=nl.pairs.copy(), count=nl.count.copy(), xi=nl.xi.copy(),
                  constants=nl.constants.copy(),
                  ref_pos=nl.ref_pos.copy(), builds=nl.builds.copy())
    nl = replace(nl, **(arrays | nl_changes))
    wall = wl.TopWall(s.wall.state.copy(), s.wall.params.copy(), s.wall.xi.copy())
    return replace(s, particles=p, neighbours=nl, wall=wall, clock=s.clock.copy())


def test_history_survives_forced_rebuilds(loaded_packing):
    s = loaded_packing
    springs = _springs(s)
    assert len(springs) > 100
    # Python rebuild (renumbers the pairs) keeps every spring of a touching pair
    t = _twin(s)
    t.neighbours.pairs[: t.neighbours.n_pairs] = t.neighbours.pairs[t.neighbours.n_pairs - 1::-1]
    t.neighbours.xi[: t.neighbours.n_pairs] = t.neighbours.xi[t.neighbours.n_pairs - 1::-1]
    t = replace(t, neighbours=rebuild(t.neighbours, t.particles, t.length_x, t.law))
    assert _springs(t) == springs
    u = _twin(s)
    compute_forces(u)
    compute_forces(t)
    f0 = u.particles.force
    np.testing.assert_allclose(t.particles.force, f0, rtol=0, atol=1e-12 * np.abs(f0).max())
    # rebuilds inside the step: (a) a plain one, (b) one that overflows the capacity and is
    # finished in Python. Both must give the trajectory of the twin that did not rebuild.
    ref = advance(_twin(s), 50)
    n = s.neighbours.n_pairs
    plain = _twin(s)
    plain.neighbours.ref_pos[:] += 10 * D            # "moved too far": rebuild at the next step
    over = _twin(s, pairs=s.neighbours.pairs[:n].copy(), xi=s.neighbours.xi[:n].copy(),
                 constants=s.neighbours.constants[:n].copy(),
                 skin=2 * s.neighbours.skin)         # a wider skin finds more pairs than fit
    over.neighbours.ref_pos[:] += 10 * D
    for t in (plain, over):
        b0 = int(t.neighbours.builds[0])
        t = advance(t, 50)
        assert t.neighbours.builds[0] > b0
        np.testing.assert_allclose(t.particles.pos, ref.particles.pos, rtol=0, atol=1e-12 * D)
        np.testing.assert_allclose(t.particles.vel, ref.particles.vel, rtol=0,
                                   atol=1e-9 * np.abs(ref.particles.vel).max())
        got, want = _springs(t), _springs(ref)
        assert got.keys() == want.keys()
        np.testing.assert_allclose([got[k] for k in want], list(want.values()), rtol=1e-9)
    assert over.neighbours.pairs.shape[0] == n   # the twin's own array was too small ...
    assert t.neighbours.pairs.shape[0] > n       # ... and the system got a larger one


def test_separation_resets_the_spring():
    s, i = pressed_disk("grain", ft=0.5 * 0.4 * FN, lock_rotation=True)
    s = advance(s, 2000)
    assert s.neighbours.xi[0] != 0.0
    s.particles.ext_force[i] = (0.0, 0.5)          # pull it off
    s = advance(s, 2000)
    assert s.particles.pos[i, 1] > R_BIG + D / 2
    assert s.neighbours.n_pairs == 1 and s.neighbours.xi[0] == 0.0


def test_oscillator_bound_closed_forms():
    assert oscillator_bound(1.0, 0.0) == pytest.approx(2.0, rel=1e-9)    # leapfrog: 2/omega
    assert oscillator_bound(0.0, 3.0) == pytest.approx(1 / 6, rel=1e-9)  # predictor: 1/(2c)
    assert oscillator_bound(0.0, 0.0) == math.inf
    # just inside, the step map is stable; just outside, it is not
    for w, c in ((1.0, 0.2155), (1.22, 3.0)):
        b = oscillator_bound(w, c)
        assert np.max(np.abs(np.linalg.eigvals(_step_map(0.99 * b, w, c)))) <= 1 + 1e-9
        assert np.max(np.abs(np.linalg.eigvals(_step_map(1.01 * b, w, c)))) > 1 + 1e-9


def test_stiff_tangential_spring_sets_the_step_bound():
    # kt = 20 kn: omega_t = sqrt(3 kt/m) = 7.7 omega0 sets the bound; a sticking undamped
    # contact is stable just below it and blows up just above it (bound of the actual scheme)
    s, i = pressed_disk("plane", v0=1e-4, mu_s=1e3, restitution=1.0, zeta_t=0.0, kt_ratio=20.0)
    m = s.particles.mass[i]
    assert stable_dt(s.particles, s.law) == pytest.approx(2 / math.sqrt(3 * 20 * KN / m), rel=1e-6)
    amplitude = {}
    for factor in (0.98, 1.02):
        t = replace(_plane_copy(s), dt_si=factor * stable_dt(s.particles, s.law))
        xi = []
        for _ in range(30):
            t = advance(t, 10)
            xi.append(abs(t.wall.xi[i]))
        amplitude[factor] = max(xi)
    # just above the bound the oscillation grows until the contact slides at mu_s fn
    assert amplitude[1.02] == pytest.approx(1e3 * FN / (20 * KN), rel=0.01)
    assert amplitude[0.98] < 1e-3 * amplitude[1.02]


def _plane_copy(s):
    wall = wl.TopWall(s.wall.state.copy(), s.wall.params.copy(), s.wall.xi.copy())
    return replace(s, particles=s.particles.copy(), wall=wall, clock=s.clock.copy())
