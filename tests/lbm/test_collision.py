"""Closed-form checks of the MRT collision against the paper's matrices (eqs. A5-A7)."""
import numpy as np
import pytest

from simulator.lbm import fields
from simulator.lbm.collision import MAGIC_LAMBDA, Relaxation
from simulator.lbm.lattice import EX, EY, M, M_NORM2, OPP, W
from simulator.lbm.solver import Fluid, FluidState, step


def reference_step(fi, rel, force):
    """Periodic stream (np.roll) + collision m* = m - S(m - m_eq) + (I - S/2) F_m with M^-1."""
    streamed = np.stack([np.roll(np.roll(fi[i], EY[i], 0), EX[i], 1) for i in range(9)])
    m = np.tensordot(M, streamed, 1)
    rho = m[0]
    jx, jy = m[3] + 0.5 * force[0], m[5] + 0.5 * force[1]
    ux, uy = jx / rho, jy / rho
    jj = (jx**2 + jy**2) / rho
    meq = np.array([rho, -2 * rho + 3 * jj, rho - 3 * jj, jx, -jx, jy, -jy,
                    (jx**2 - jy**2) / rho, jx * jy / rho])
    uf = ux * force[0] + uy * force[1]
    one = np.ones_like(rho)
    fm = np.array([0 * one, 6 * uf, -6 * uf, force[0] * one, -force[0] * one, force[1] * one,
                   -force[1] * one, 2 * (ux * force[0] - uy * force[1]), ux * force[1] + uy * force[0]])
    s = np.diag([0, rel.s_e, rel.s_eps, 0, rel.s_q, 0, rel.s_q, rel.s_nu, rel.s_nu])
    mout = m - np.tensordot(s, m - meq, 1) + np.tensordot(np.eye(9) - s / 2, fm, 1)
    return np.tensordot(np.linalg.inv(M), mout, 1)


def test_lattice_constants_are_consistent():
    assert np.isclose(W.sum(), 1.0)
    assert np.all(EX[OPP] == -EX) and np.all(EY[OPP] == -EY)
    # Rows of M are orthogonal, so M^-1 = M^T diag(1/|row|^2) as the kernel assumes.
    np.testing.assert_allclose(M @ M.T, np.diag(M_NORM2), atol=0)
    np.testing.assert_array_equal(M[3], EX)
    np.testing.assert_array_equal(M[5], EY)


def test_equilibrium_moments_are_those_of_eq_A7():
    rho, ux, uy = 1.07, 0.04, -0.03
    m = M @ fields.equilibrium(rho, ux, uy)[:, 0, 0]
    jx, jy = rho * ux, rho * uy
    jj = (jx**2 + jy**2) / rho
    expected = [rho, -2 * rho + 3 * jj, rho - 3 * jj, jx, -jx, jy, -jy, (jx**2 - jy**2) / rho, jx * jy / rho]
    np.testing.assert_allclose(m, expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("rel", [Relaxation.mrt(0.505), Relaxation.mrt(1.7, s_e=1.19, s_eps=1.4),
                                 Relaxation.bgk(0.8)])
@pytest.mark.parametrize("force", [(0.0, 0.0), (1e-3, -2e-3), (0.0, 1e-3)])
def test_fused_kernel_equals_matrix_reference(rel, force):
    """Both compiled collisions: without a force (no forcing terms) and with one, also a force
    along y alone (the kernel's switch reads both components)."""
    rng = np.random.default_rng(1)
    ny, nx = 5, 7
    fi = fields.equilibrium(1 + 0.01 * rng.standard_normal((ny, nx)), 0.05 * rng.standard_normal((ny, nx)),
                            0.05 * rng.standard_normal((ny, nx))) * (1 + 0.01 * rng.standard_normal((9, ny, nx)))
    out = step(Fluid(rel, force_lu=force), FluidState.from_interior(fi))
    # Only round-off separates the two: the kernel's factorised moments vs a 9x9 product.
    np.testing.assert_allclose(out.interior(), reference_step(fi, rel, force), rtol=0, atol=1e-14)


def test_bgk_is_mrt_with_equal_rates():
    r = Relaxation.bgk(0.9)
    assert r.s_e == r.s_eps == r.s_q == r.s_nu == pytest.approx(1 / 0.9)


def test_magic_parameter_sets_s_q():
    for tau in (0.51, 0.8, 2.0, 5.0):
        assert Relaxation.mrt(tau).magic == pytest.approx(MAGIC_LAMBDA, rel=1e-12)
    assert Relaxation.mrt(0.8, magic=0.25).magic == pytest.approx(0.25)
    assert Relaxation.mrt(0.8).nu_lu == pytest.approx(0.1)


@pytest.mark.parametrize("tau", [0.5, 0.3, -1.0, float("nan")])
def test_tau_at_or_below_one_half_is_refused(tau):
    with pytest.raises(ValueError, match="tau"):
        Relaxation.mrt(tau)
    with pytest.raises(ValueError, match="tau"):
        Relaxation.bgk(tau)


def test_rates_outside_zero_two_are_refused():
    with pytest.raises(ValueError, match="s_e"):
        Relaxation(s_e=2.5, s_eps=1.0, s_q=1.0, s_nu=1.0)
    with pytest.raises(ValueError, match="Lambda"):
        Relaxation.mrt(0.8, magic=0.0)
