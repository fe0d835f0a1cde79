"""Pair law (A9)+(A10) with the tangential spring in closed form, periodic images, validation."""
import math

import numpy as np
import pytest

from simulator.dem import contacts as ct
from simulator.dem.integrate import compute_forces
from simulator.dem.particles import make_particles

from .systems import KN, RHO, D, two_grains


def test_normal_force_is_spring_plus_dashpot():
    law = ct.PairLaw(KN, 0.5, 0.4).row()
    m_eff = 1e-3
    fn, ft, xi = ct.pair_force(1e-6, 0.02, 0.0, 0.0, m_eff, law)
    gamma_n = 2 * ct.damping_ratio(0.5) * math.sqrt(KN * m_eff)
    assert fn == pytest.approx(KN * 1e-6 + gamma_n * 0.02, rel=1e-14)
    assert ft == 0.0 and xi == 0.0


def test_without_spring_the_law_is_a10_exactly():
    # kt = 0: F_T = -sign(vt) min(gamma_t |vt|, mu_s |fn|), bit for bit, whatever xi holds
    law = ct.PairLaw(KN, 0.5, 0.4, kt_ratio=0.0).row()
    m_eff = 1e-3
    gamma_t = 2 * ct.damping_ratio(0.5) * math.sqrt(KN * m_eff)
    for vt in (1e-6, 1e-3, 1.0, 100.0, -100.0, -1e-4):
        for xi in (0.0, 3e-4, -1.0):
            fn, ft, xi_out = ct.pair_force(1e-6, 0.0, vt, xi, m_eff, law)
            # regularized Coulomb: viscous below the threshold, mu_s |fn| above, opposing the slip
            assert ft == -math.copysign(min(gamma_t * abs(vt), 0.4 * abs(fn)), vt)
            assert xi_out == xi  # nothing to cut back: a spring of zero stiffness holds no force
    assert abs(ct.pair_force(1e-6, 0.0, 100.0, 0.0, m_eff, law)[1]) == pytest.approx(0.4 * KN * 1e-6)


def test_spring_sticks_below_and_slides_at_the_coulomb_limit():
    law = ct.PairLaw(KN, 0.5, 0.4, kt_ratio=0.5).row()
    kt = 0.5 * KN
    m_eff = 1e-3
    h = 1e-6
    gamma_t = 2 * ct.damping_ratio(0.5) * math.sqrt(KN * m_eff)
    limit = 0.4 * KN * h
    # sticking: F_T = -(kt xi + gamma_t vt), the spring kept
    for xi, vt in ((0.3 * limit / kt, 0.0), (-0.5 * limit / kt, 1e-4), (0.0, -1e-4)):
        fn, ft, xi_out = ct.pair_force(h, 0.0, vt, xi, m_eff, law)
        assert ft == pytest.approx(-(kt * xi + gamma_t * vt), rel=1e-14)
        assert xi_out == xi
    # sliding: |F_T| = mu_s fn opposing the trial force, the spring cut back to the limit
    for xi, vt in ((3 * limit / kt, 0.0), (-2 * limit / kt, -1e-3), (0.0, 100.0)):
        fn, ft, xi_out = ct.pair_force(h, 0.0, vt, xi, m_eff, law)
        assert ft == pytest.approx(-math.copysign(limit, kt * xi + gamma_t * vt), rel=1e-14)
        assert abs(kt * xi_out) <= limit * (1 + 1e-15)
        if abs(kt * xi) > limit:
            assert kt * xi_out == pytest.approx(math.copysign(limit, xi), rel=1e-14)
        else:
            assert xi_out == xi  # slid on the damping alone: the spring is within the limit


def test_frictionless_row_gives_no_tangential_force():
    law = ct.PairLaw(KN, 0.5, 0.0).row()
    fn, ft, xi = ct.pair_force(1e-6, 0.0, 5.0, 1e-4, 1e-3, law)
    assert ft == 0.0 and xi == 0.0


def test_sliding_grain_torque_and_force_directions():
    # grain 0 slides along +x on top of grain 1: friction on 0 points -x, on 1 +x
    L = 20 * D
    pos = np.array([[L / 2, 5 * D + 0.999 * D], [L / 2, 5 * D]])
    p = make_particles(pos, np.array([D / 2, D / 2]), RHO, vel=np.array([[1.0, 0.0], [0, 0]]))
    from simulator.dem.integrate import make_system
    s = make_system(p, ct.law_table(ct.PairLaw(KN, 0.5, 0.4)), L)
    f = p.force
    assert f[0, 0] < 0 < f[1, 0]
    assert abs(f[0, 0]) == pytest.approx(0.4 * abs(f[0, 1]), rel=1e-12)  # saturated
    np.testing.assert_allclose(f[0], -f[1], rtol=1e-14)
    # torque = r x f: contact point of 0 at (0, -r) with f = (-F, 0) gives -rF (clockwise, it
    # starts rolling forward); contact point of 1 at (0, +r) with (+F, 0) gives -rF as well
    lever = D / 2 - 0.0005 * D
    assert p.torque[0] == pytest.approx(lever * f[0, 0], rel=1e-12) and p.torque[0] < 0
    assert p.torque[1] == pytest.approx(p.torque[0], rel=1e-12)


def test_periodic_images_interact_across_x():
    L = 20 * D
    # centres 0.3 d apart through the periodic boundary x = 0 = L
    pos = np.array([[0.1 * D, 5 * D], [L - 0.2 * D, 5 * D]])
    p = make_particles(pos, np.array([D / 2, D / 2]), RHO)
    from simulator.dem.integrate import make_system
    s = make_system(p, ct.law_table(ct.PairLaw(KN, 0.5, 0.4)), L)
    assert s.neighbours.n_pairs == 1
    overlap = D - 0.3 * D
    # grain 0 is to the right of its image neighbour: pushed +x by kn * overlap
    assert p.force[0, 0] == pytest.approx(KN * overlap, rel=1e-12)
    assert p.force[1, 0] == pytest.approx(-KN * overlap, rel=1e-12)
    assert abs(p.force[0, 1]) < 1e-12 * KN * overlap


@pytest.mark.parametrize("bad, match", [(dict(kn_si=0.0), "kn_si must be > 0"),
                                        (dict(kn_si=-1.0), "kn_si must be > 0"),
                                        (dict(kn_si=KN, restitution=0.0), r"\(0, 1\]"),
                                        (dict(kn_si=KN, restitution=1.2), r"\(0, 1\]"),
                                        (dict(kn_si=KN, mu_s=-0.1), "mu_s"),
                                        (dict(kn_si=KN, kt_ratio=-0.5), "kt_ratio")])
def test_bad_law_parameters_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        ct.PairLaw(**bad)


def test_bad_radius_refused():
    with pytest.raises(ValueError, match=r"radius\[1\] = 0.0"):
        make_particles(np.zeros((2, 2)), np.array([1e-3, 0.0]), RHO)


def test_law_table_per_pair_of_types():
    table = ct.law_table(ct.PairLaw(KN, 0.5, 0.4), plane=ct.PairLaw(KN, 0.5, 0.0))
    assert table[0, 0, ct.MU_S] == 0.4
    assert table[0, ct.TYPE_FLAT_WALL, ct.MU_S] == table[ct.TYPE_FLAT_WALL, 0, ct.MU_S] == 0.0
