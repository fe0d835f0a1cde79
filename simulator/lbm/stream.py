"""Fused stream-collide kernel (pull scheme, two buffers).

    f_dst[i](x) = C[ f_src[0](x - e_0), ..., f_src[8](x - e_8) ]_i

``f_src`` holds post-collision distributions of the previous step with its halo already filled
by the boundaries; the kernel reads it and writes the interior of ``f_dst``. No boundary logic
runs inside the loop: walls and periodicity live in the halo (:mod:`simulator.lbm.boundaries`),
and moving grains in the slots of their solid nodes that fluid nodes pull
(:func:`simulator.coupling.owner_scan.bounce_back_owned`).

Moving grains need no option: their solid nodes run through the same kernel (what they pull
is read by no fluid node but through the slots the grains wrote), because a test in the loop
that skipped them kept it scalar, at ~twice the vectorised step's cost (benchmarks/coupled.md,
"Solid nodes collided too").
"""
from numba import njit, prange

from simulator.lbm._flags import KERNEL
from simulator.lbm.collision import collide_node


@njit(inline="always", **KERNEL)
def _collide_row(a0, a1, a2, a3, a4, a5, a6, a7, a8, b0, b1, b2, b3, b4, b5, b6, b7, b8, nx,
                 s_e, s_eps, s_q, s_nu, fx, fy, forced):
    """Pull and collide one row: the a_i are the source rows each direction pulls from, the
    b_i the destination row; ``forced`` a constant at each call (:func:`collide_node`)."""
    for x in range(1, nx + 1):
        g0, g1, g2, g3, g4, g5, g6, g7, g8 = collide_node(
            a0[x], a1[x - 1], a2[x - 1], a3[x], a4[x + 1], a5[x + 1], a6[x + 1], a7[x],
            a8[x - 1], s_e, s_eps, s_q, s_nu, fx, fy, forced)
        b0[x] = g0
        b1[x] = g1
        b2[x] = g2
        b3[x] = g3
        b4[x] = g4
        b5[x] = g5
        b6[x] = g6
        b7[x] = g7
        b8[x] = g8


@njit(parallel=True, **KERNEL)
def stream_collide(f_src, f_dst, nx, s_e, s_eps, s_q, s_nu, fx, fy):
    """One LBM step on the interior ``1..ny, 1..nx`` of padded arrays ``f[9, ny+2, row]``;
    writes the interior of ``f_dst``. A zero body force (fx = fy = 0) runs the collision
    compiled without the forcing terms."""
    ny = f_src.shape[1] - 2
    forced = fx != 0.0 or fy != 0.0
    for y in prange(1, ny + 1):
        # Row views: the pulled neighbour of direction i sits in row y - e_y[i], column x - e_x[i].
        a0 = f_src[0, y]
        a1 = f_src[1, y]
        a2 = f_src[2, y - 1]
        a3 = f_src[3, y - 1]
        a4 = f_src[4, y - 1]
        a5 = f_src[5, y]
        a6 = f_src[6, y + 1]
        a7 = f_src[7, y + 1]
        a8 = f_src[8, y + 1]
        b0 = f_dst[0, y]
        b1 = f_dst[1, y]
        b2 = f_dst[2, y]
        b3 = f_dst[3, y]
        b4 = f_dst[4, y]
        b5 = f_dst[5, y]
        b6 = f_dst[6, y]
        b7 = f_dst[7, y]
        b8 = f_dst[8, y]
        if forced:
            _collide_row(a0, a1, a2, a3, a4, a5, a6, a7, a8, b0, b1, b2, b3, b4, b5, b6, b7,
                         b8, nx, s_e, s_eps, s_q, s_nu, fx, fy, True)
        else:
            _collide_row(a0, a1, a2, a3, a4, a5, a6, a7, a8, b0, b1, b2, b3, b4, b5, b6, b7,
                         b8, nx, s_e, s_eps, s_q, s_nu, fx, fy, False)
