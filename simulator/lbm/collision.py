"""MRT collision on the paper's moment basis (Appendix A, eqs. A5-A7), with Guo forcing.

Post-collision moments (eq. A6, plus the forcing term of Guo, Zheng & Shi 2002 in moment space)

    m* = m - S (m - m_eq) + (I - S/2) F_m,      S = diag(0, s_e, s_eps, 0, s_q, 0, s_q, s_nu, s_nu)

with the equilibrium moments of eq. (A7), written with j = rho u = sum_i f_i e_i + F/2,

    m_eq = (rho, -2 rho + 3 |j|^2/rho, rho - 3 |j|^2/rho, j_x, -j_x, j_y, -j_y,
            (j_x^2 - j_y^2)/rho, j_x j_y/rho)

and the forcing moments F_m = (0, 6 u.F, -6 u.F, F_x, -F_x, F_y, -F_y, 2(u_x F_x - u_y F_y),
u_x F_y + u_y F_x). The shear viscosity is nu = (1/s_nu - 1/2)/3 (lattice units).

BGK is the special case of equal rates, through the same kernel.
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from simulator.lbm._flags import FASTMATH

MAGIC_LAMBDA = 3.0 / 16.0


@dataclass(frozen=True)
class Relaxation:
    """Relaxation rates of the non-conserved moments (lattice units, each in (0, 2)).

    ``s_nu`` relaxes the stress moments p_xx, p_xy and sets the viscosity; ``s_q`` the energy
    flux q_x, q_y; ``s_e``, ``s_eps`` the energy and its square.
    """

    s_e: float
    s_eps: float
    s_q: float
    s_nu: float

    def __post_init__(self):
        for name in ("s_e", "s_eps", "s_q", "s_nu"):
            value = getattr(self, name)
            if not (0.0 < value < 2.0):
                raise ValueError(f"relaxation rate {name}={value!r} must lie in (0, 2); "
                                 f"rates outside make the collision unstable")

    @property
    def tau(self) -> float:
        return 1.0 / self.s_nu

    @property
    def nu_lu(self) -> float:
        """Kinematic viscosity in lattice units, nu = (tau - 1/2)/3."""
        return (1.0 / self.s_nu - 0.5) / 3.0

    @property
    def magic(self) -> float:
        """Lambda = (1/s_nu - 1/2)(1/s_q - 1/2); 3/16 puts halfway walls exactly midway."""
        return (1.0 / self.s_nu - 0.5) * (1.0 / self.s_q - 0.5)

    @classmethod
    def mrt(cls, tau: float, magic: float = MAGIC_LAMBDA, s_e: float | None = None,
            s_eps: float | None = None) -> "Relaxation":
        """MRT rates: s_nu = 1/tau, s_q from the magic parameter Lambda (default 3/16).

        s_e and s_eps (bulk viscosity, energy square) default to s_nu. Measured here
        (tests/lbm/test_stability_window.py): with the magic s_q, which tends to 0 as tau -> 1/2,
        Lallemand & Luo's s_e = 1.19, s_eps = 1.4 make the shear layer blow up below tau = 0.52,
        while s_e = s_eps = s_nu stays stable down to tau = 0.503. The shear cell uses
        s_e = s_eps = 1.5 (``resolution.bulk_rate``), which an undriven packing needs at low tau
        (tests/coupling/test_undriven_packing.py).
        """
        _check_tau(tau)
        if not magic > 0.0:
            raise ValueError(f"magic parameter Lambda={magic!r} must be > 0 (default 3/16)")
        s_nu = 1.0 / tau
        s_q = 1.0 / (0.5 + magic / (tau - 0.5))
        return cls(s_e=s_nu if s_e is None else s_e, s_eps=s_nu if s_eps is None else s_eps,
                   s_q=s_q, s_nu=s_nu)

    @classmethod
    def bgk(cls, tau: float) -> "Relaxation":
        """Single relaxation time: all rates equal to 1/tau."""
        _check_tau(tau)
        s = 1.0 / tau
        return cls(s_e=s, s_eps=s, s_q=s, s_nu=s)


def _check_tau(tau: float) -> None:
    if not (tau > 0.5):
        raise ValueError(f"relaxation time tau={tau!r} must be > 0.5 (nu = (tau - 1/2)/3 > 0); "
                         "increase the viscosity, the time step or the resolution")


@njit(inline="always", error_model="numpy", fastmath=FASTMATH)
def collide_node(f0, f1, f2, f3, f4, f5, f6, f7, f8, s_e, s_eps, s_q, s_nu, fx, fy, forced):
    """Post-collision distributions of one node (eqs. A5-A7 with Guo forcing).

    Works on the deviation of each non-conserved moment from equilibrium and maps it back with
    M^-1 = M^T diag(1/|row|^2): 6 moments, no 9x9 product. ``forced`` False (a constant at the
    call site) leaves the forcing terms out of the compiled node: the compiler may not drop a
    product with a zero force itself (it must keep NaN and infinity), and an unforced step is
    measurably faster without them (benchmarks/README.md).
    """
    # Moments of eq. (A5) through shared pair sums and differences (about half the additions
    # of the plain matrix rows; the compiler may not reassociate floating-point sums itself).
    s15 = f1 + f5
    s37 = f3 + f7
    s26 = f2 + f6
    s48 = f4 + f8
    d15 = f1 - f5
    d37 = f3 - f7
    d26 = f2 - f6
    d84 = f8 - f4
    axis_sum = s15 + s37
    diag_sum = s26 + s48
    dp = d26 + d84
    dm = d26 - d84

    rho = f0 + axis_sum + diag_sum
    e = -4.0 * f0 - axis_sum + 2.0 * diag_sum
    eps = 4.0 * f0 - 2.0 * axis_sum + diag_sum
    jx = d15 + dp
    jy = d37 + dm
    if forced:
        jx += 0.5 * fx
        jy += 0.5 * fy
    qx = -2.0 * d15 + dp
    qy = -2.0 * d37 + dm
    pxx = s15 - s37
    pxy = s26 - s48

    inv_rho = 1.0 / rho
    ux = jx * inv_rho
    uy = jy * inv_rho
    jj = (jx * jx + jy * jy) * inv_rho

    # Moment changes divided by the squared row norms (36, 36, 12, 12, 4, 4; 6 for j).
    d_e = -s_e * (e - (-2.0 * rho + 3.0 * jj))
    d_eps = -s_eps * (eps - (rho - 3.0 * jj))
    d_qx = -s_q * (qx + jx)
    d_qy = -s_q * (qy + jy)
    d_pxx = -s_nu * (pxx - (jx * ux - jy * uy))
    d_pxy = -s_nu * (pxy - jx * uy)
    if forced:  # (I - S/2) F_m
        uf = ux * fx + uy * fy
        d_e += (1.0 - 0.5 * s_e) * 6.0 * uf
        d_eps -= (1.0 - 0.5 * s_eps) * 6.0 * uf
        d_qx -= (1.0 - 0.5 * s_q) * fx
        d_qy -= (1.0 - 0.5 * s_q) * fy
        d_pxx += (1.0 - 0.5 * s_nu) * 2.0 * (ux * fx - uy * fy)
        d_pxy += (1.0 - 0.5 * s_nu) * (ux * fy + uy * fx)
    d_e *= 1.0 / 36.0
    d_eps *= 1.0 / 36.0
    d_qx *= 1.0 / 12.0
    d_qy *= 1.0 / 12.0
    d_pxx *= 0.25
    d_pxy *= 0.25

    axis = -d_e - 2.0 * d_eps
    diag = 2.0 * d_e + d_eps
    cx = -2.0 * d_qx
    cy = -2.0 * d_qy
    dx = d_qx
    dy = d_qy
    if forced:
        cx += fx * (1.0 / 6.0)
        cy += fy * (1.0 / 6.0)
        dx += fx * (1.0 / 6.0)
        dy += fy * (1.0 / 6.0)
    axis_p = axis + d_pxx
    axis_m = axis - d_pxx
    diag_p = diag + d_pxy
    diag_m = diag - d_pxy
    dxy_p = dx + dy
    dxy_m = dx - dy
    return (
        f0 - 4.0 * d_e + 4.0 * d_eps,
        f1 + axis_p + cx,
        f2 + diag_p + dxy_p,
        f3 + axis_m + cy,
        f4 + diag_m - dxy_m,
        f5 + axis_p - cx,
        f6 + diag_p - dxy_p,
        f7 + axis_m - cy,
        f8 + diag_m + dxy_m,
    )
