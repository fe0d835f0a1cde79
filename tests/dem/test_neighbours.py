"""Cell-list neighbour search against brute force; overflow and reallocation; the pairs' law
constants."""
import math

import numpy as np

from simulator.dem import contacts as ct
from simulator.dem import pair_law as pl
from simulator.dem.neighbours import build_pairs, make_neighbour_list
from simulator.dem.particles import BOTTOM, FREE, make_particles

from .systems import KN, RHO, D

LAW = ct.law_table(ct.PairLaw(KN, 0.5, 0.4), bottom=ct.PairLaw(2 * KN, 0.3, 0.6, zeta_t=0.7))


def _brute(pos, radius, kind, L, skin):
    out = set()
    n = len(radius)
    for i in range(n):
        for j in range(i + 1, n):
            if kind[i] != FREE and kind[j] != FREE:
                continue
            dx = pos[j, 0] - pos[i, 0]
            dx -= L * np.rint(dx / L)
            if np.hypot(dx, pos[j, 1] - pos[i, 1]) < radius[i] + radius[j] + skin:
                out.add((i, j))
    return out


def test_cell_lists_match_brute_force_with_periodic_x():
    rng = np.random.default_rng(1)
    n, L = 300, 30 * D
    pos = np.stack([rng.uniform(0, L, n), rng.uniform(0, 10 * D, n)], axis=1)
    kind = np.where(rng.uniform(size=n) < 0.1, BOTTOM, FREE)
    p = make_particles(pos, rng.uniform(0.375, 0.625, n) * D, RHO, kind=kind)
    nl = make_neighbour_list(p, L, 0.2 * D, LAW, capacity=8)  # overflows, then reallocates
    assert nl.pairs.shape[0] >= nl.n_pairs > 8
    got = {tuple(sorted(map(int, pr))) for pr in nl.pairs[:nl.n_pairs]}
    want = _brute(p.pos, p.radius, p.kind, L, 0.2 * D)
    assert got == want
    assert any(abs(p.pos[i, 0] - p.pos[j, 0]) > L / 2 for i, j in want)  # images are included


def test_overflow_reports_needed_capacity():
    rng = np.random.default_rng(2)
    n, L = 100, 10 * D
    pos = np.stack([rng.uniform(0, L, n), rng.uniform(0, 10 * D, n)], axis=1)
    p = make_particles(pos, np.full(n, 0.5 * D), RHO)
    small = np.zeros((3, 2), np.int64)
    need = build_pairs(p.pos, p.radius, p.kind, L, 1.2 * D, 0.2 * D, small)
    big = np.zeros((need, 2), np.int64)
    assert build_pairs(p.pos, p.radius, p.kind, L, 1.2 * D, 0.2 * D, big) == need > 3


def test_each_listed_pair_carries_the_constants_of_its_law_after_any_build():
    """The constants the force loop reads, (kn, gamma_n, kt, gamma_t, mu_s) with
    gamma = 2 zeta sqrt(kn m_eff), are those of the pair's own types and masses (free-free and
    free-glued rows differ here), after a build that overflowed and reallocated too; and the
    force of a pair from them is bitwise the force of the law evaluated on the spot."""
    rng = np.random.default_rng(3)
    n, L = 200, 20 * D
    pos = np.stack([rng.uniform(0, L, n), rng.uniform(0, 8 * D, n)], axis=1)
    kind = np.where(rng.uniform(size=n) < 0.2, BOTTOM, FREE)
    p = make_particles(pos, rng.uniform(0.375, 0.625, n) * D, RHO, kind=kind)
    nl = make_neighbour_list(p, L, 0.2 * D, LAW, capacity=8)
    assert nl.n_pairs > 8 and nl.constants.shape == (nl.pairs.shape[0], pl.N_CONSTANTS)
    for k, (i, j) in enumerate(nl.pairs[:nl.n_pairs]):
        row = LAW[p.kind[i], p.kind[j]]
        # a glued grain's mass is infinite in the contact: m_eff from the free partners only
        m_eff = 1.0 / sum(1.0 / p.mass[g] for g in (i, j) if p.kind[g] == FREE)
        gamma = 2.0 * math.sqrt(row[ct.KN] * m_eff)
        np.testing.assert_allclose(nl.constants[k], [row[ct.KN], gamma * row[ct.ZETA_N], row[ct.KT],
                                                     gamma * row[ct.ZETA_T], row[ct.MU_S]],
                                   rtol=1e-14)
        on_the_spot = ct.pair_force(1e-5 * D, 1e-3, -2e-3, 3e-7 * D,
                                    1.0 / (p.inv_mass[i] + p.inv_mass[j]), row)
        assert ct.constant_force(1e-5 * D, 1e-3, -2e-3, 3e-7 * D, *nl.constants[k]) == on_the_spot
    assert len({tuple(c) for c in nl.constants[:nl.n_pairs]}) > 2  # types and masses differ
