"""Grains -> solid nodes and boundary links (simulator.coupling.mapping)."""
import math

import numpy as np
import pytest

from simulator.coupling.mapping import GAP_MIN_LU, map_grains, remap
from simulator.lbm.lattice import EX, EY


def node_xy(ny, nx):
    """Coordinates (x, y) of interior node (j, i) at (i - 1/2, j - 1/2), arrays (ny, nx)."""
    return np.meshgrid(np.arange(1, nx + 1) - 0.5, np.arange(1, ny + 1) - 0.5)


@pytest.mark.parametrize("center", [(20.0, 18.0), (20.37, 18.81), (19.5, 17.5)])
def test_disk_solid_nodes_are_those_inside_the_hydrodynamic_radius(center):
    r, gap = 9.0, 1.0
    m = map_grains([center], [r], 40, 44, gap)
    x, y = node_xy(40, 44)
    inside = (x - center[0]) ** 2 + (y - center[1]) ** 2 < (r - gap) ** 2
    np.testing.assert_array_equal(~m.fluid_mask(), inside)
    n = m.solid_start[1]
    # Gauss circle problem: |N - pi R^2| is bounded by the number of nodes the perimeter crosses,
    # well below 2 pi R (= 50 here) and in practice a few nodes; 2 pi R is the safe bound.
    assert abs(n - math.pi * (r - gap) ** 2) < 2 * math.pi * (r - gap)
    assert m.solid_y.shape == (n,) and np.all(m.owner[m.solid_y, m.solid_x] == 0)
    assert np.all(m.owner[0] == -1) and np.all(m.owner[-1] == -1)


def test_links_join_fluid_nodes_to_the_disk_and_none_is_missed():
    ny, nx = 30, 32
    m = map_grains([[15.2, 14.6]], [7.0], ny, nx, gap_lu=1.0)
    solid = ~m.fluid_mask()
    links = set(zip(m.link_y.tolist(), m.link_x.tolist(), m.link_dir.tolist()))
    assert len(links) == m.link_y.size  # each link once
    expected = set()
    for j in range(1, ny + 1):
        for i in range(1, nx + 1):
            if solid[j - 1, i - 1]:
                continue
            for d in range(1, 9):
                js, is_ = j + EY[d], (i + EX[d] - 1) % nx + 1
                if 1 <= js <= ny and solid[js - 1, is_ - 1]:
                    expected.add((j, i, d))
    assert links == expected


def test_periodic_wrap_in_x():
    ny, nx = 24, 20
    r = 6.0
    # A disk centred on the periodic edge: half of it on each side.
    m = map_grains([[0.3, 12.0]], [r], ny, nx, gap_lu=1.0)
    shifted = map_grains([[10.3, 12.0]], [r], ny, nx, gap_lu=1.0)
    # Same shape, moved by nx/2 columns.
    np.testing.assert_array_equal(np.roll(shifted.fluid_mask(), -10, axis=1), m.fluid_mask())
    solid_cols = np.flatnonzero((~m.fluid_mask()).any(axis=0)) + 1
    assert 1 in solid_cols and nx in solid_cols
    assert m.link_y.size == shifted.link_y.size
    # Links across the edge exist: a fluid node in column 1 pointing west into column nx.
    west = (m.link_x == 1) & (EX[m.link_dir] == -1)
    assert np.any(west & (m.owner[m.link_y + EY[m.link_dir], nx] == 0))


@pytest.mark.parametrize("gap", [GAP_MIN_LU, 1.0])
@pytest.mark.parametrize("angle", [0.0, 0.3, math.pi / 4, 1.1])
def test_touching_disks_keep_a_fluid_node_between_them(gap, angle):
    r = 6.0
    rng = np.random.default_rng(int(10 * angle) + int(100 * gap))
    for _ in range(20):
        c = np.array([20.0, 20.0]) + rng.uniform(0, 1, 2)
        u = np.array([math.cos(angle), math.sin(angle)])
        pos = [c - r * u, c + r * u]  # touching: centres 2 r apart, contact point c
        m = map_grains(pos, [r, r], 40, 40, gap)
        x, y = node_xy(40, 40)
        near = (x - c[0]) ** 2 + (y - c[1]) ** 2 <= gap ** 2
        assert near.any()
        assert np.all(m.fluid_mask()[near])  # the contact's neighbourhood stays fluid
        assert m.conflicts == 0
        # No link joins two grains: every link's fluid end is fluid (checked by construction)
        # and no solid node of grain 0 is a lattice neighbour of one of grain 1.
        o = m.owner
        s0 = np.argwhere(o == 0)
        for d in range(1, 9):
            nb = o[s0[:, 0] + EY[d], s0[:, 1] + EX[d]]
            assert not np.any(nb == 1)


@pytest.mark.parametrize("gap", [0.0, 0.5, 0.7, -1.0, float("nan")])
def test_gap_that_leaves_no_fluid_node_is_refused(gap):
    with pytest.raises(ValueError, match="gap_lu"):
        map_grains([[10.0, 10.0]], [5.0], 20, 20, gap)


def test_radius_not_larger_than_gap_is_refused():
    with pytest.raises(ValueError, match="grain 1"):
        map_grains([[5.0, 5.0], [12.0, 5.0]], [3.0, 1.0], 20, 20, 1.0)


def test_remap_clears_old_nodes_and_matches_a_fresh_mapping():
    old = map_grains([[10.0, 10.0], [25.3, 14.2]], [5.0, 4.0], 30, 36, gap_lu=1.0)
    old_solid = (old.solid_y.copy(), old.solid_x.copy())
    new = remap(old, [[11.4, 10.2], [25.3, 15.9]])
    fresh = map_grains([[11.4, 10.2], [25.3, 15.9]], [5.0, 4.0], 30, 36, gap_lu=1.0)
    np.testing.assert_array_equal(new.owner, fresh.owner)
    np.testing.assert_array_equal(new.link_start, fresh.link_start)
    assert set(zip(new.link_y, new.link_x, new.link_dir)) == set(
        zip(fresh.link_y, fresh.link_x, fresh.link_dir))
    assert old_solid[0].size == old.solid_start[-1]  # old lists still usable for the refill


def test_partial_remaps_give_the_mapping_of_a_fresh_build():
    """Many grains jiggled by small steps: each remap lists anew only the grains that may have
    crossed a node (displacement >= their margin), keeping the others' nodes and links. After
    300 remaps the owner map, every grain's solid nodes and its links must equal a fresh
    map_grains at the final positions (as sets: the order inside a grain may differ)."""
    import numpy as np

    from simulator.coupling.mapping import map_grains, remap

    rng = np.random.default_rng(3)
    ny, nx = 60, 64
    # 12 disks on a grid, 2.2 node gaps between contact circles (r = 4, spacing 10.2 ... 10.8)
    pos = np.array([[5.2 + 10.6 * i, 6.0 + 10.4 * j] for i in range(6) for j in range(2)])
    radius = np.full(len(pos), 4.0)
    m = map_grains(pos, radius, ny, nx, gap_lu=1.0)
    kept = 0
    for _ in range(300):
        pos = pos + 0.01 * rng.standard_normal(pos.shape)
        pos[:, 0] %= nx
        m = remap(m, pos)
        kept += int((m.moved == 0).sum())
    assert kept > 0.5 * 300 * len(pos)  # most grains were kept most of the time
    fresh = map_grains(pos, radius, ny, nx, gap_lu=1.0)
    np.testing.assert_array_equal(m.owner, fresh.owner)
    for g in range(len(pos)):
        def nodes(mp):
            a, b = mp.solid_start[g], mp.solid_start[g + 1]
            return set(zip(mp.solid_y[a:b], mp.solid_x[a:b]))

        def links(mp):
            a, b = mp.link_start[g], mp.link_start[g + 1]
            return set(zip(mp.link_y[a:b], mp.link_x[a:b], mp.link_dir[a:b]))

        assert nodes(m) == nodes(fresh) and links(m) == links(fresh)


def test_counted_links_and_owner_halo_follow_partial_remaps():
    """links=False keeps only the link counts: after 200 partial remaps of grains crossing the
    periodic x edge they equal those of a fresh listed build, and the owner's halo columns hold
    the periodic images of columns nx and 1 (what the fused step reads unwrapped)."""
    rng = np.random.default_rng(5)
    ny, nx = 40, 44
    pos = np.array([[1.0, 8.0], [12.0, 20.0], [25.0, 9.0], [40.0, 30.0]])
    radius = np.array([5.0, 6.0, 4.5, 5.5])
    m = map_grains(pos, radius, ny, nx, gap_lu=1.0, links=False)
    assert not m.links and m.link_y.size == 0
    for _ in range(200):
        pos = pos + [0.05, 0.0] + 0.01 * rng.standard_normal(pos.shape)
        pos[:, 0] %= nx
        m = remap(m, pos)
        o = m.owner
        np.testing.assert_array_equal(o[1:-1, 0], o[1:-1, nx])
        np.testing.assert_array_equal(o[1:-1, nx + 1], o[1:-1, 1])
    fresh = map_grains(pos, radius, ny, nx, gap_lu=1.0)
    np.testing.assert_array_equal(m.owner, fresh.owner)
    np.testing.assert_array_equal(m.link_start, fresh.link_start)
