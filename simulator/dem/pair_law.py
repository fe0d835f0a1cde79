"""The layout of the pair-law table and the constants of one pair (:mod:`simulator.dem.contacts`).

``law[type_i, type_j, :] = (kn, zeta_n, zeta_t, mu_s, kt)`` over the types of the two bodies.
What the force of a pair needs of it, (kn, gamma_n, kt, gamma_t, mu_s) with the dampings
gamma = 2 zeta sqrt(kn m_eff), m_eff = m_i m_j / (m_i + m_j), depends only on the pair's types
and masses: the neighbour list computes it once per pair at each build (:func:`fill_constants`)
instead of the force loop at every step (a division and a root per touching pair), in the same
order of operations, so that the forces are bitwise those of the law evaluated on the spot.
"""
from __future__ import annotations

import math

from numba import njit

KN, ZETA_N, ZETA_T, MU_S, KT = 0, 1, 2, 3, 4
N_LAW = 5
#: columns of a pair's constants: kn, gamma_n, kt, gamma_t, mu_s
C_KN, C_GAMMA_N, C_KT, C_GAMMA_T, C_MU_S = 0, 1, 2, 3, 4
N_CONSTANTS = 5


@njit(cache=True, inline="always", error_model="numpy")
def constants(m_eff, row):
    """(kn, gamma_n, kt, gamma_t, mu_s) of a pair with effective mass m_eff and law ``row``."""
    root = math.sqrt(row[KN] * m_eff)
    return row[KN], 2.0 * row[ZETA_N] * root, row[KT], 2.0 * row[ZETA_T] * root, row[MU_S]


@njit(cache=True, error_model="numpy")
def fill_constants(pairs, n_pairs, inv_mass, kind, law, out):
    """out[k] = :func:`constants` of listed pair k = (i, j), m_eff = 1 / (1/m_i + 1/m_j)."""
    for k in range(n_pairs):
        i = pairs[k, 0]
        j = pairs[k, 1]
        kn, gamma_n, kt, gamma_t, mu_s = constants(1.0 / (inv_mass[i] + inv_mass[j]),
                                                   law[kind[i], kind[j]])
        out[k, C_KN] = kn
        out[k, C_GAMMA_N] = gamma_n
        out[k, C_KT] = kt
        out[k, C_GAMMA_T] = gamma_t
        out[k, C_MU_S] = mu_s
