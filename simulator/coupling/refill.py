"""Moving grains across the lattice: covered and uncovered nodes.

When a grain moves, nodes change sides. A *covered* node (fluid -> solid) simply leaves the
fluid: the next ``apply`` fills it with the solid equilibrium. An *uncovered* node (solid ->
fluid) needs a fluid state; it gets the equilibrium at the mean density of its fluid neighbours
and the local solid velocity (the usual refill, e.g. Caiazzo 2008; Wen et al. 2014, Sec. 3):

    f_q(x) = f_eq_q(rho_bar, u_s(x)),   rho_bar = mean over the D2Q9 neighbours that were
                                        already fluid,  u_s = U + Omega z x (x - X).

The momentum of the fluid destroyed on covered nodes, sum_q e_q f_q(x), and the momentum given to
new fluid on uncovered nodes, rho_bar u_s(x), are returned per grain (and their moments about
its centre) so that the caller can hand them to the grains: with them fluid + grains conserve
momentum across covering and uncovering (issue 4, item 4).

Mass. Streaming, collision and resting bounce-back conserve the fluid's mass exactly, but the
moving-wall terms of the links add sum (f_opp - f_j) ~ rho_0 U per unit width at the front
and remove ~ rho_0 U at the back (the bounce-back uses the reference density rho_0, see
:mod:`simulator.coupling.exchange`), while covering removes ~ rho(front) U and the refill adds
~ rho_bar(back) U. The two pairs cancel only to leading order: for a disk (r_h = 5) dragged at
U = 0.03 along a 24 x 48 channel (tau = 0.8) the mean fluid density drifts by -1.3e-6 per step
without end (-5e-8 per step when the links used the local density: the front/back density
difference then cancelled in part). ``move_grains`` therefore returns this defect
to the fluid: per grain,

    defect = mass_links + sum_uncovered (rho_bar - rho_0) - sum_covered (rho_c - rho_0),

rho_0 = ``rho_solid`` (the reference density), is removed in equal shares from the fluid ends of
the grain's links as -defect/n on their rest population f_0 (no momentum). Only the volumetric
part rho_0 (N_unc - N_cov), the lattice's fluctuating count of fluid nodes, is left, and the
link mass of the last step until the next move returns it, so the fluid mass is
M(t) = M(0) + rho_0 (N_fluid(t) - N_fluid(0)) to round-off and the mean density cannot drift.
(``conserve_mass=False`` gives the plain refill.)

Which force to give the grains is :mod:`simulator.coupling.step`'s choice (classical exchange
+ these impulses, averaged over two lattice steps): the fluid loses exactly the classical
exchange sum e_j (f_j + f_opp) through the links, so with the impulses fluid + grain momentum is
conserved to round-off (tests/coupling/test_refill.py). The impulses fluctuate by rho u_s per
node as a staircase disk gains and loses nodes, but their sum telescopes to
rho u_s (N_solid(t) - N_solid(0)), bounded, so the averaging removes most of it. How this
compares with Wen's exchange was measured: docs/records/moving-grains.md.

Call :func:`move_grains` between two fluid steps, on the state's stored (post-collision)
distributions, after the DEM has moved the grains. Cost: ~ the area of the grains that passed
their margin for a mapping with link lists (:mod:`simulator.coupling.mapping`), ~ the nodes
near each grain's circle for the fused step's (:mod:`simulator.coupling.band`).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from simulator.coupling.exchange import MovingGrains, set_equilibrium, solid_velocity
from simulator.coupling.band import (KEY_SLACK_LU, band_fits, build_band, change_owner,
                                      column_offset, inside, rebuild)
from simulator.coupling.mapping import (KERNEL, _box, _positions, clear_solid,
                                         mapping_from, moved_grains, relink, set_owner,
                                         wrap_index)
from simulator.frozen import evolve
from simulator.lbm.lattice import EX, EY, W

_UNCOVERED = -2  # transient owner mark of a node uncovered by this move, until its refill


@njit(inline="always", **KERNEL)
def _cover(f, j, i, g, dx, dy, rho_0, ex, ey, impulse, angular, defect):
    """The momentum of the fluid on node (j, i), covered by grain g (lever arm dx, dy), to the
    grain; its (rho - rho_0) out of the grain's defect (as :func:`covered_momentum`)."""
    px = 0.0
    py = 0.0
    rho = 0.0
    for q in range(9):
        px += ex[q] * f[q, j, i]
        py += ey[q] * f[q, j, i]
        rho += f[q, j, i]
    defect[g] -= rho - rho_0
    impulse[g, 0] += px
    impulse[g, 1] += py
    angular[g] += dx * py - dy * px


@njit(inline="always", **KERNEL)
def _refill(f, owner, y, x, g, nx, ny, pos, vel, omega, rho_0, ex, ey, w, impulse, angular,
            defect):
    """Node (y, x), uncovered by grain g, given f_eq(rho_bar, u_s) (module docstring): rho_bar
    over its neighbours fluid before the move (owner -1; rho_0 without any), u_s grain g's
    velocity there; the momentum given out of g's impulses, (rho_bar - rho_0) into its defect."""
    rho_sum = 0.0
    count = 0
    for d in range(1, 9):
        yn = y + ey[d]
        if yn < 1 or yn > ny:
            continue
        xn = wrap_index(x + ex[d], nx)
        if owner[yn, xn] != -1:
            continue  # solid, or uncovered itself: no fluid state yet
        for q in range(9):
            rho_sum += f[q, yn, xn]
        count += 1
    rho = rho_sum / count if count > 0 else rho_0
    ux, uy, rx, ry = solid_velocity(g, y, x, nx, pos, vel, omega)
    set_equilibrium(f, y, x, rho, ux, uy, ex, ey, w)
    impulse[g, 0] -= rho * ux
    impulse[g, 1] -= rho * uy
    angular[g] -= rx * rho * uy - ry * rho * ux
    defect[g] += rho - rho_0


@njit(**KERNEL)
def covered_momentum(f, nx, owner_old, pos_new, r_h, moved, rho_0, ex, ey, impulse, angular,
                     defect):
    """Add to ``impulse[g]`` (N, 2) and ``angular[g]`` (N,) the momentum of the fluid nodes that
    grain g's new disk covers (fluid in ``owner_old``, inside r_h of ``pos_new[g]``), subtract
    their sum (rho - rho_0) from ``defect[g]``; return their number. Only the ``moved`` grains
    can cover a node. Runs before the owner map is updated."""
    ny = owner_old.shape[0] - 2
    n = 0
    for g in range(r_h.shape[0]):
        if not moved[g]:
            continue
        r2 = r_h[g] * r_h[g]
        ja, jb = _box(pos_new[g, 1], r_h[g], 1, ny)
        ia, ib = _box(pos_new[g, 0], r_h[g], 1, 0)
        for j in range(ja, jb + 1):
            dy = j - 0.5 - pos_new[g, 1]
            for ii in range(ia, ib + 1):
                dx = ii - 0.5 - pos_new[g, 0]
                if dx * dx + dy * dy >= r2:
                    continue
                i = wrap_index(ii, nx)
                if owner_old[j, i] >= 0:
                    continue
                _cover(f, j, i, g, dx, dy, rho_0, ex, ey, impulse, angular, defect)
                n += 1
    return n


@njit(**KERNEL)
def refill_uncovered(f, nx, owner, old_start, old_y, old_x, moved, pos, vel, omega, rho_0, ex,
                     ey, w, impulse, angular, defect):
    """Refill the nodes of the old solid lists that ``owner`` (already updated) calls fluid;
    subtract the momentum given to them from ``impulse``/``angular`` of the grain that left them
    and add their sum (rho_bar - rho_0) to its ``defect``; return their number. A node with no
    older fluid neighbour gets ``rho_0``. Only the ``moved`` grains can uncover a node."""
    ny = owner.shape[0] - 2
    n_grains = old_start.shape[0] - 1
    for g in range(n_grains):
        if moved[g]:
            for m in range(old_start[g], old_start[g + 1]):
                if owner[old_y[m], old_x[m]] == -1:
                    owner[old_y[m], old_x[m]] = _UNCOVERED
    n = 0
    for g in range(n_grains):
        if not moved[g]:
            continue
        for m in range(old_start[g], old_start[g + 1]):
            y = old_y[m]
            x = old_x[m]
            if owner[y, x] != _UNCOVERED:
                continue
            _refill(f, owner, y, x, g, nx, ny, pos, vel, omega, rho_0, ex, ey, w, impulse,
                    angular, defect)
            n += 1
    for g in range(n_grains):
        if moved[g]:
            for m in range(old_start[g], old_start[g + 1]):
                if owner[old_y[m], old_x[m]] == _UNCOVERED:
                    owner[old_y[m], old_x[m]] = -1
    return n


@njit(**KERNEL)
def restore_mass(f, link_start, link_y, link_x, defect):
    """Remove ``defect[g]`` from the fluid ends of grain g's links, -defect/n each (n links; a
    node with several links takes several shares), on the rest population f_0: it carries no
    momentum, and one write per link instead of nine keeps this cheap (at Phi = 0.8 and d/dx =
    8 there are more links than a tenth of the nodes; the nine strided writes of a w_q-weighted
    share cost 2.5 ms per step on 256 x 320, more than the fluid step). The next collision
    spreads the share over the other populations."""
    for g in range(link_start.shape[0] - 1):
        n = link_start[g + 1] - link_start[g]
        if n == 0:
            continue
        share = -defect[g] / n
        for k in range(link_start[g], link_start[g + 1]):
            f[0, link_y[k], link_x[k]] += share


@njit(**KERNEL)
def mass_shares(link_start, defect, share):
    """share[g] = -defect[g] / n_g (n_g links; 0 without links): what :func:`restore_mass` adds
    per link, for the fused step to add as it streams (one share per bounced population)."""
    for g in range(link_start.shape[0] - 1):
        n = link_start[g + 1] - link_start[g]
        share[g] = -defect[g] / n if n > 0 else 0.0


@njit(**KERNEL)
def move_kernel(f, nx, owner, pos, vel, omega, r_h, moved, ref_pos, margin, old_start, old_y,
                old_x, old_link_start, old_link_y, old_link_x, old_link_dir, mass_lu, rho_0,
                links, conserve_mass):
    """The cover, relist and refill of :func:`move_grains` in one compiled call (no NumPy glue
    between seven calls) for the ``moved`` grains (:func:`simulator.coupling.mapping.
    moved_grains`): cover, clear and relist them, refill, mass defect. Returns (ref_pos,
    margin, the lists of :func:`simulator.coupling.mapping.relink`, impulse, angular, share,
    n_covered, n_uncovered); ``ref_pos``, ``margin`` are new arrays, the old lists stay valid."""
    n = r_h.shape[0]
    impulse = np.zeros((n, 2))
    angular = np.zeros(n)
    defect = mass_lu.copy()
    n_cov = covered_momentum(f, nx, owner, pos, r_h, moved, rho_0, EX, EY, impulse, angular,
                             defect)
    clear_solid(owner, old_start, old_y, old_x, moved)
    ref_new = ref_pos.copy()
    margin_new = margin.copy()
    listed = relink(owner, pos, r_h, moved, old_start, old_y, old_x, old_link_start, old_link_y,
                    old_link_x, old_link_dir, ref_new, margin_new, links)
    n_unc = refill_uncovered(f, nx, owner, old_start, old_y, old_x, moved, pos, vel, omega,
                             rho_0, EX, EY, W, impulse, angular, defect)
    share = np.zeros(n)
    link_start, link_y, link_x = listed[4], listed[5], listed[6]
    if conserve_mass and links:
        restore_mass(f, link_start, link_y, link_x, defect)
    elif conserve_mass:  # the fused step adds it as it streams (no link list to walk here)
        mass_shares(link_start, defect, share)
    return ref_new, margin_new, listed, impulse, angular, share, n_cov, n_unc


@njit(**KERNEL)
def _room(a, n):
    """``a``, or a longer copy of it, with room for n entries."""
    if n <= a.shape[0]:
        return a
    b = np.empty(max(n, 2 * a.shape[0]), dtype=a.dtype)
    b[:a.shape[0]] = a
    return b


@njit(inline="always", **KERNEL)
def _on_its_side(owner, j, i, g, pos, r_h, nx):
    """Whether node (j, i) is already on grain g's side of its circle (nothing to do)."""
    return inside(j, i, g, pos, r_h, nx) == (owner[j, i] == g)


@njit(inline="always", **KERNEL)
def _visit(f, owner, j, i, g, pos, r_h, nx, ny, rho_0, impulse, angular, defect, link_count,
           changed, pair_y, pair_x, pair_g, n_pairs, unc_y, unc_x, unc_g, n_unc):
    """Node (j, i) put on grain g's side of its circle: covered (its momentum to g), uncovered
    (marked, listed for the refill), or claimed as a pair when another grain holds it (the
    arrays have room). Returns (n_pairs, n_unc, 1 if covered else 0)."""
    dx = column_offset(i, pos[g, 0], nx)
    dy = j - 0.5 - pos[g, 1]
    cur = owner[j, i]
    if dx * dx + dy * dy < r_h[g] * r_h[g]:
        if cur == g:
            return n_pairs, n_unc, 0
        if cur >= 0:  # held by another grain: a claim, once
            for p in range(n_pairs):
                if pair_y[p] == j and pair_x[p] == i and pair_g[p] == g:
                    return n_pairs, n_unc, 0
            pair_y[n_pairs] = j
            pair_x[n_pairs] = i
            pair_g[n_pairs] = g
            return n_pairs + 1, n_unc, 0
        covered = 0
        if cur == -1:  # (an uncovered node is handed over: no fluid state to take)
            _cover(f, j, i, g, dx, dy, rho_0, EX, EY, impulse, angular, defect)
            covered = 1
        change_owner(owner, j, i, nx, ny, g, link_count, EX, EY)
        changed[g] = 1
        return n_pairs, n_unc, covered
    if cur == g:
        change_owner(owner, j, i, nx, ny, _UNCOVERED, link_count, EX, EY)
        unc_y[n_unc] = j
        unc_x[n_unc] = i
        unc_g[n_unc] = g
        changed[g] = 1
        return n_pairs, n_unc + 1, 0
    return n_pairs, n_unc, 0


@njit(**KERNEL)
def band_move_kernel(f, nx, owner, pos, vel, omega, r_h, start, count, node_y, node_x, key, ref,
                     reach, width, link_count, pair_y, pair_x, pair_g, n_pairs, mass_lu, rho_0,
                     conserve_mass):
    """:func:`move_kernel` for a mapping with a band (:mod:`simulator.coupling.band`): each
    grain's side tested on the prefix of its band that its displacement can have moved across
    (on the boxes of its old and new disks when it jumped farther than the band), covered
    nodes given to it with their momentum, uncovered ones marked, claims on nodes another grain
    holds kept as pairs and granted when it lets them go; then the refill of
    :func:`refill_uncovered` and the mass shares. Updates ``owner``, the band and
    ``link_count`` in place. Returns (impulse, angular, share, n_covered, n_uncovered, changed
    (N,) int8, link_start, pair_y, pair_x, pair_g, n_pairs)."""
    ny = owner.shape[0] - 2
    n = r_h.shape[0]
    impulse = np.zeros((n, 2))
    angular = np.zeros(n)
    defect = mass_lu.copy()
    changed = np.zeros(n, dtype=np.int8)
    # each grain's displacement from its band's centre, and room for what it can change: the
    # band (or, after a jump past it, the boxes of its old and new disks)
    need = np.empty(n)
    delta = np.empty(n)
    room = 0
    for g in range(n):
        ddx = pos[g, 0] - ref[g, 0]
        ddx -= nx * np.rint(ddx / nx)
        ddy = pos[g, 1] - ref[g, 1]
        delta[g] = math.sqrt(ddx * ddx + ddy * ddy)
        need[g] = max(reach[g], delta[g])
        if need[g] + KEY_SLACK_LU < width:
            room += count[g]
        else:
            room += int((2 * (r_h[g] + reach[g]) + 3) ** 2 + (2 * r_h[g] + 2) ** 2)
    unc_y = np.empty(room, dtype=np.int64)
    unc_x = np.empty(room, dtype=np.int64)
    unc_g = np.empty(room, dtype=np.int64)
    pair_y, pair_x, pair_g = (_room(pair_y, n_pairs + room), _room(pair_x, n_pairs + room),
                              _room(pair_g, n_pairs + room))
    n_unc = 0
    n_cov = 0
    for g in range(n):
        if need[g] + KEY_SLACK_LU < width:  # the band prefix holds every node that can change side
            for m in range(start[g], start[g] + count[g]):
                if key[m] > need[g] + KEY_SLACK_LU:
                    break
                if _on_its_side(owner, node_y[m], node_x[m], g, pos, r_h, nx):
                    continue
                n_pairs, n_unc, c = _visit(
                    f, owner, node_y[m], node_x[m], g, pos, r_h, nx, ny, rho_0, impulse,
                    angular, defect, link_count, changed, pair_y, pair_x, pair_g, n_pairs, unc_y,
                    unc_x, unc_g, n_unc)
                n_cov += c
        else:  # a jump past the band: the boxes of both disks (the old one holds its nodes)
            old_r = r_h[g] + reach[g] + KEY_SLACK_LU
            for sweep in range(2):
                cx = ref[g, 0] if sweep == 0 else pos[g, 0]
                cy = ref[g, 1] if sweep == 0 else pos[g, 1]
                ja, jb = _box(cy, old_r if sweep == 0 else r_h[g], 1, ny)
                ia, ib = _box(cx, old_r if sweep == 0 else r_h[g], 1, 0)
                for j in range(ja, jb + 1):
                    for ii in range(ia, ib + 1):
                        n_pairs, n_unc, c = _visit(
                            f, owner, j, wrap_index(ii, nx), g, pos, r_h, nx, ny, rho_0,
                            impulse, angular, defect, link_count, changed, pair_y, pair_x,
                            pair_g, n_pairs, unc_y, unc_x, unc_g, n_unc)
                        n_cov += c
        if need[g] + KEY_SLACK_LU >= width or delta[g] > 0.5 * width:
            rebuild(g, pos[g, 0], pos[g, 1], r_h[g], ny, nx, width, start, count, node_y, node_x,
                    key, ref, reach)
        else:
            reach[g] = delta[g]
    # claims: granted when the node was let go, dropped when the claimant left it
    kept = 0
    for p in range(n_pairs):
        j, i, g = pair_y[p], pair_x[p], pair_g[p]
        cur = owner[j, i]
        if cur == g or not inside(j, i, g, pos, r_h, nx):
            continue
        if cur < 0:  # let go: covered or handed over as any node the grain reaches
            n_pairs, n_unc, c = _visit(
                f, owner, j, i, g, pos, r_h, nx, ny, rho_0, impulse, angular, defect,
                link_count, changed, pair_y, pair_x, pair_g, n_pairs, unc_y, unc_x, unc_g, n_unc)
            n_cov += c
            continue
        pair_y[kept], pair_x[kept], pair_g[kept] = j, i, g
        kept += 1
    # refill the nodes still uncovered from their fluid neighbours (refill_uncovered's rule)
    refilled = 0
    for u in range(n_unc):
        y, x, g = unc_y[u], unc_x[u], unc_g[u]
        if owner[y, x] != _UNCOVERED:
            continue  # handed to another grain
        _refill(f, owner, y, x, g, nx, ny, pos, vel, omega, rho_0, EX, EY, W, impulse, angular,
                defect)
        refilled += 1
    for u in range(n_unc):
        if owner[unc_y[u], unc_x[u]] == _UNCOVERED:
            set_owner(owner, unc_y[u], unc_x[u], nx, -1)
    link_start = np.zeros(n + 1, dtype=np.int64)
    for g in range(n):
        link_start[g + 1] = link_start[g] + link_count[g]
    share = np.zeros(n)
    if conserve_mass:
        mass_shares(link_start, defect, share)
    return (impulse, angular, share, n_cov, refilled, changed, link_start, pair_y, pair_x,
            pair_g, kept)


def _move_band(grains: MovingGrains, f, nx, pos, vel, omega, conserve_mass):
    """:func:`move_grains` on the band of a fused-step mapping (built at its first move)."""
    old = grains.mapping
    band = old.band if old.band is not None else build_band(old)
    (impulse, angular, share, n_cov, n_unc, changed, link_start, pair_y, pair_x, pair_g,
     n_pairs) = band_move_kernel(
        f, nx, old.owner, pos, vel, omega, old.r_h, band.start, band.count, band.node_y,
        band.node_x, band.key, band.ref, band.reach, band.width, band.link_count, band.pair_y,
        band.pair_x, band.pair_g, band.n_pairs, grains.mass_lu, grains.rho_solid, conserve_mass)
    band = evolve(band, pair_y=pair_y, pair_x=pair_x, pair_g=pair_g, n_pairs=int(n_pairs))
    none = np.empty(0, dtype=np.int64)
    new = evolve(old, solid_y=none, solid_x=none, solid_start=none, link_y=none, link_x=none,
                 link_dir=none, link_start=link_start, links=False, conflicts=int(n_pairs),
                 ref_pos=band.ref, margin=band.width - band.reach, moved=changed, band=band)
    moved_to = evolve(grains, mapping=new, pos_lu=pos, vel_lu=vel, omega_lu=omega,
                      share_lu=share)
    return moved_to, impulse, angular, int(n_cov), int(n_unc)


def move_grains(grains: MovingGrains, f: np.ndarray, nx: int, pos_lu, vel_lu, omega_lu,
                conserve_mass: bool = True, by_band: bool = True):
    """Grains at new positions and velocities: remap, refill uncovered nodes in ``f``.

    Returns ``(moved, impulse (N, 2), angular_impulse (N,), n_covered, n_uncovered)``: the new
    component (its force buffers shared with ``grains``) and the momentum the grains receive
    from covered minus uncovered nodes, in lattice units (per step: a force). ``f`` is the
    state's stored array, between two steps. Put the new component in the fluid with
    :func:`simulator.coupling.exchange.with_grains` before the next step (or pass it to
    :func:`simulator.coupling.exchange.stream_with_grains`, which a mapping without link lists
    needs: its mass defect is then in ``share_lu`` instead of already in ``f``). ``grains.mass_lu``
    must be the link mass of the step just taken (the one ``apply`` wrote), as it is when this
    follows the step. A mapping without link lists is moved by its band
    (:mod:`simulator.coupling.band`, built at its first move; ``by_band=False``: by the area
    scans, the reference it is tested against), which it updates in place; a listed mapping's
    solid lists stay valid. The owner map is the new mapping's in both cases.
    """
    n = grains.mapping.n_grains
    pos = _positions(np.array(pos_lu, dtype=np.float64), n)
    vel = np.array(vel_lu, dtype=np.float64).reshape(n, 2)
    omega = np.array(omega_lu, dtype=np.float64).reshape(n)
    return move_fresh(grains, f, nx, pos, vel, omega, conserve_mass, by_band)


def move_fresh(grains: MovingGrains, f: np.ndarray, nx: int, pos: np.ndarray, vel: np.ndarray,
               omega: np.ndarray, conserve_mass: bool = True, by_band: bool = True):
    """:func:`move_grains` for arrays handed over as the coupled step makes them: float64,
    C-contiguous, (N, 2), (N, 2), (N,), finite positions; kept without a copy or a check."""
    old = grains.mapping
    if old.band is not None or (by_band and not old.links and band_fits(old)):
        return _move_band(grains, f, nx, pos, vel, omega, conserve_mass)
    moved = moved_grains(old, pos)  # the others crossed no node: nothing to cover or refill
    ref_pos, margin, listed, impulse, angular, share, n_cov, n_unc = move_kernel(
        f, nx, old.owner, pos, vel, omega, old.r_h, moved, old.ref_pos, old.margin,
        old.solid_start, old.solid_y, old.solid_x, old.link_start, old.link_y, old.link_x,
        old.link_dir, grains.mass_lu, grains.rho_solid, old.links, conserve_mass)
    new = mapping_from(old.owner, old.r_h, old.gap_lu, old.links, ref_pos, margin, moved, listed)
    moved_to = evolve(grains, mapping=new, pos_lu=pos, vel_lu=vel, omega_lu=omega,
                      share_lu=share)
    return moved_to, impulse, angular, int(n_cov), int(n_unc)
