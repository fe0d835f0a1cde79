"""Verlet neighbour list built from cell lists, periodic in x, with fixed capacity.

A pair (i < j) is listed when its gap is below ``skin``; the list stays valid until some grain has
moved more than skin/2 since the build (then no unlisted pair can touch). Building costs O(N):
grains are binned in square cells of side >= 2 r_max + skin and only the 3 x 3 neighbouring cells
are searched. Pairs of two glued grains are never listed (they cannot move relative to each other
in a way that matters, and their infinite masses would make m_eff undefined).

The pair array has a fixed capacity. A build that finds more pairs than fit writes none beyond the
capacity and reports the count needed; :func:`rebuild` then reallocates in Python (outside the
kernels) and builds again.

Pair constants: ``constants[k]`` holds what the force loop needs of the law for listed pair k
(:mod:`simulator.dem.pair_law`), filled at every build from the grains' masses and the law table,
which a list is therefore built with.

Contact history: ``xi[k]`` is the tangential spring elongation of listed pair k (see
``contacts``). A rebuild renumbers the pairs, so :func:`rebuild_pairs` carries each elongation
over by pair identity (i, j), i < j: a contact keeps its spring across any number of rebuilds. A
pair that leaves the list has a gap above skin/2, so it had separated and its spring is dropped
(separation already zeroes it in the force loop); a new pair starts at 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from simulator.dem.pair_law import N_CONSTANTS, fill_constants
from simulator.dem.particles import FREE, Particles


@dataclass(frozen=True)
class NeighbourList:
    """pairs (capacity, 2) int64; count[0] = listed pairs (<= capacity: a build that would
    overflow leaves the list as it was, see :func:`rebuild_pairs`);
    xi (capacity,) tangential spring elongation of each listed pair [m]; constants (capacity,
    5) each listed pair's law constants (module docstring);
    ref_pos (N, 2) positions at the last build; skin [m]; cell_size [m]; builds[0] counter."""

    pairs: np.ndarray
    count: np.ndarray
    xi: np.ndarray
    constants: np.ndarray
    ref_pos: np.ndarray
    skin: float
    cell_size: float
    builds: np.ndarray

    @property
    def n_pairs(self) -> int:
        return int(self.count[0])


@njit(cache=True, inline="always", error_model="numpy")
def _list_if_close(i, j, pos, radius, skin, length_x, pairs, count):
    """Append the pair (i, j) if its gap, periodic in x, is below the skin; returns the new
    count, which keeps growing past the capacity so that the caller can tell the overflow."""
    dx = pos[j, 0] - pos[i, 0]
    dx -= length_x * np.rint(dx / length_x)
    dy = pos[j, 1] - pos[i, 1]
    reach = radius[i] + radius[j] + skin
    if dx * dx + dy * dy < reach * reach:
        if count < pairs.shape[0]:
            pairs[count, 0] = i
            pairs[count, 1] = j
        count += 1
    return count


@njit(cache=True, error_model="numpy")
def build_pairs(pos, radius, kind, length_x, cell_size, skin, pairs):
    """Fill ``pairs`` with every pair whose gap < skin; returns the number found (all of them,
    even those beyond ``pairs.shape[0]``, so that an overflow tells the capacity needed)."""
    n = pos.shape[0]
    ncx = int(length_x / cell_size)
    count = 0
    if ncx < 3:
        # Too narrow for distinct 3 x 3 neighbourhoods in x: direct search (tiny test systems).
        for i in range(n):
            for j in range(i + 1, n):
                if kind[i] != FREE and kind[j] != FREE:
                    continue
                count = _list_if_close(i, j, pos, radius, skin, length_x, pairs, count)
        return count
    cwx = length_x / ncx
    ymin = pos[0, 1]
    ymax = pos[0, 1]
    for i in range(n):
        ymin = min(ymin, pos[i, 1])
        ymax = max(ymax, pos[i, 1])
    ncy = int((ymax - ymin) / cell_size) + 1
    head = np.full(ncx * ncy, -1, np.int64)
    nxt = np.empty(n, np.int64)
    cell = np.empty(n, np.int64)
    for i in range(n):
        cx = int((pos[i, 0] - length_x * math.floor(pos[i, 0] / length_x)) / cwx)
        cx = min(cx, ncx - 1)
        cy = min(int((pos[i, 1] - ymin) / cell_size), ncy - 1)
        c = cy * ncx + cx
        cell[i] = c
        nxt[i] = head[c]
        head[c] = i
    for i in range(n):
        cx = cell[i] % ncx
        cy = cell[i] // ncx
        for oy in range(-1, 2):
            ky = cy + oy
            if ky < 0 or ky >= ncy:
                continue
            for ox in range(-1, 2):
                kx = (cx + ox) % ncx
                j = head[ky * ncx + kx]
                while j >= 0:
                    if j > i and (kind[i] == FREE or kind[j] == FREE):
                        count = _list_if_close(i, j, pos, radius, skin, length_x, pairs, count)
                    j = nxt[j]
    return count


@njit(cache=True, error_model="numpy")
def carry_history(old_pairs, old_xi, n_old, pairs, n_new, xi, n_grains):
    """xi[k] = the elongation old_xi[m] of the same pair (old_pairs[m] == pairs[k]), else 0.

    O(N + pairs): the old pairs with a nonzero spring are bucketed by their first grain, and
    each new pair searches only the bucket of its first grain (a few contacts)."""
    start = np.zeros(n_grains + 1, np.int64)
    for m in range(n_old):
        if old_xi[m] != 0.0:
            start[old_pairs[m, 0] + 1] += 1
    for i in range(n_grains):
        start[i + 1] += start[i]
    slot = start[:-1].copy()
    order = np.empty(start[n_grains], np.int64)
    for m in range(n_old):
        if old_xi[m] != 0.0:
            i = old_pairs[m, 0]
            order[slot[i]] = m
            slot[i] += 1
    for k in range(n_new):
        i = pairs[k, 0]
        j = pairs[k, 1]
        h = 0.0
        for q in range(start[i], start[i + 1]):
            if old_pairs[order[q], 1] == j:
                h = old_xi[order[q]]
                break
        xi[k] = h


@njit(cache=True, error_model="numpy")
def rebuild_pairs(pos, radius, kind, inv_mass, law, length_x, cell_size, skin, pairs, count, xi,
                  constants):
    """Build the list in place, carry the spring elongations over (:func:`carry_history`) and
    fill the pairs' law constants.

    Returns the number of pairs found. If it exceeds the capacity, pairs, count, xi and
    constants are left as they were (the caller reallocates and calls again)."""
    n_old = count[0]
    old_pairs = pairs[:n_old].copy()
    old_xi = xi[:n_old].copy()
    need = build_pairs(pos, radius, kind, length_x, cell_size, skin, pairs)
    if need > pairs.shape[0]:
        pairs[:n_old] = old_pairs
        return need
    carry_history(old_pairs, old_xi, n_old, pairs, need, xi, pos.shape[0])
    fill_constants(pairs, need, inv_mass, kind, law, constants)
    count[0] = need
    return need


@njit(cache=True, error_model="numpy")
def needs_rebuild(pos, ref_pos, length_x, skin):
    """True when a grain moved more than skin/2 (minimum image in x) since the last build."""
    limit = 0.25 * skin * skin
    for i in range(pos.shape[0]):
        dx = pos[i, 0] - ref_pos[i, 0]
        dx -= length_x * np.rint(dx / length_x)
        dy = pos[i, 1] - ref_pos[i, 1]
        if dx * dx + dy * dy > limit:
            return True
    return False


def make_neighbour_list(p: Particles, length_x: float, skin: float, law: np.ndarray,
                        capacity: int | None = None) -> NeighbourList:
    """Allocate and build a list (``law``: the pair-law table of :mod:`simulator.dem.contacts`);
    cell size = 2 r_max + skin."""
    if not skin > 0:
        raise ValueError(f"skin must be > 0 (got {skin}); a tenth of the mean diameter is typical")
    cell = 2.0 * float(p.radius.max()) + skin
    cap = capacity if capacity is not None else 4 * p.n + 16
    nl = NeighbourList(pairs=np.zeros((cap, 2), np.int64), count=np.zeros(1, np.int64),
                       xi=np.zeros(cap), constants=np.zeros((cap, N_CONSTANTS)),
                       ref_pos=p.pos.copy(), skin=float(skin), cell_size=cell,
                       builds=np.zeros(1, np.int64))
    return rebuild(nl, p, length_x, law)


def rebuild(nl: NeighbourList, p: Particles, length_x: float, law: np.ndarray) -> NeighbourList:
    """Build in place, keeping the contact history; on overflow reallocate with 50 % headroom
    (old pairs and elongations copied) and build again."""
    need = rebuild_pairs(p.pos, p.radius, p.kind, p.inv_mass, law, length_x, nl.cell_size,
                         nl.skin, nl.pairs, nl.count, nl.xi, nl.constants)
    if need > nl.pairs.shape[0]:
        cap = need + need // 2 + 16
        n = nl.n_pairs
        pairs = np.zeros((cap, 2), np.int64)
        xi = np.zeros(cap)
        pairs[:n] = nl.pairs[:n]
        xi[:n] = nl.xi[:n]
        nl = replace(nl, pairs=pairs, xi=xi, constants=np.zeros((cap, N_CONSTANTS)))
        rebuild_pairs(p.pos, p.radius, p.kind, p.inv_mass, law, length_x, nl.cell_size, nl.skin,
                      nl.pairs, nl.count, nl.xi, nl.constants)
    nl.ref_pos[:] = p.pos
    nl.builds[0] += 1
    return nl
