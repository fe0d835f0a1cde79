"""Stress tensor, anisotropies and coordination on synthetic contact sets with known answers."""
import numpy as np
import pytest

from simulator.dem.contacts import ContactSet
from simulator.dem.particles import BOTTOM, FREE, make_particles
from simulator.diagnostics.fabric import anisotropies, coordination, contact_anisotropies
from simulator.diagnostics.packing import ControlVolume, control_volume
from simulator.diagnostics.stress import contact_stress, q_over_p, shear_normal


def _contacts(rows):
    rows = np.array(rows, float)
    return ContactSet(i=rows[:, 0].astype(int), j=rows[:, 1].astype(int), fn=rows[:, 2],
                      ft=rows[:, 3], normal=rows[:, 4:6], dist=rows[:, 6], overlap=rows[:, 7])


def test_stress_of_synthetic_packing_matches_hand_value():
    # grains 0, 1 inside the volume y in [0, 2); grain 2 above it. Radii 0.5, overlap 0.1.
    pos = np.array([[1.0, 1.0], [1.9, 1.0], [1.0, 1.9 + 0.5]])
    p = make_particles(pos, np.full(3, 0.5), 1.0)
    s = 1 / np.sqrt(2)
    c = _contacts([
        # i, j, fn, ft, nx, ny, dist, overlap
        [0, 1, 2.0, 0.5, 1.0, 0.0, 0.9, 0.1],   # horizontal, both ends inside: weight 1
        [0, 2, 3.0, -1.0, 0.0, 1.0, 1.4, 0.1],  # hypothetical vertical contact to an outside grain
    ])
    cv = ControlVolume(0.0, 2.0, 4.0)
    sigma = contact_stress(c, p, cv)
    # contact 1: f_i = -2 n + 0.5 t = (-2, 0.5), l = x_i - x_j = (-0.9, 0): f (x) l
    s1 = np.array([[1.8, 0.0], [-0.45, 0.0]])
    # contact 2: n = (0, 1), t = (-1, 0): f_i = (0, -3) + (-1)(-1, 0) = (1, -3), l = (0, -1.4);
    # only grain 0 is inside: weight (0.5 - 0.05)/1.4
    s2 = np.array([[0.0, -1.4], [0.0, 4.2]]) * (0.45 / 1.4)
    np.testing.assert_allclose(sigma, (s1 + s2) / 8.0, rtol=1e-13)
    st, sn, mu = shear_normal(sigma)
    assert sn == pytest.approx(4.2 * 0.45 / 1.4 / 8)
    assert st == pytest.approx(-0.5 * (-1.4 * 0.45 / 1.4 - 0.45) / 8)


def test_q_over_p_of_a_rotated_tensor():
    # principal stresses 3 and 1 rotated by 30 degrees: q/p = 1/2 whatever the rotation
    c, s = np.cos(0.5236), np.sin(0.5236)
    R = np.array([[c, -s], [s, c]])
    assert q_over_p(R @ np.diag([3.0, 1.0]) @ R.T) == pytest.approx(0.5)


def test_anisotropy_fit_recovers_known_coefficients():
    rng = np.random.default_rng(0)
    a_c, th_c, a_n, th_n, a_t, th_t, f0 = 0.3, 2.2, 0.4, 2.0, 0.15, 2.3, 7.0
    # draw theta from P(theta) by rejection
    th = rng.uniform(0, np.pi, 600_000)
    keep = rng.uniform(0, 1 + a_c, th.size) < 1 + a_c * np.cos(2 * (th - th_c))
    th = th[keep]
    # B4 with f0 the mean normal force: the intercept c0 of <f_n>(theta) is f0 / (1 + cross term)
    c0 = f0 / (1 + 0.5 * a_c * a_n * np.cos(2 * (th_c - th_n)))
    fn = c0 * (1 + a_n * f0 / c0 * np.cos(2 * (th - th_n)))
    ft = -f0 * a_t * np.sin(2 * (th - th_t))
    r = anisotropies(th, fn, ft)
    # a_c from ~4e5 samples: standard error ~ 2/sqrt(n) ~ 3e-3, so 1e-2 is > 3 sigma
    assert r["a_c"] == pytest.approx(a_c, abs=1e-2)
    assert r["theta_c"] == pytest.approx(th_c, abs=0.03)
    # f0 is the sample mean of fn, whose P-average is f0 up to the a_c sampling error (~1e-3 f0)
    assert r["f0"] == pytest.approx(fn.mean(), rel=1e-12)
    assert r["f0"] == pytest.approx(f0, rel=3e-3)
    # the forces follow the model exactly: the least-squares Fourier coefficients are exact, so
    # the amplitudes are exact relative to the sample f0
    scale = f0 / fn.mean()
    assert r["a_n"] == pytest.approx(a_n * scale, rel=1e-10)
    assert r["theta_n"] == pytest.approx(th_n, rel=1e-10)
    assert r["a_t"] == pytest.approx(a_t * scale, rel=1e-10)
    assert r["theta_t"] == pytest.approx(th_t, rel=1e-10)


def test_tangential_direction_is_that_of_the_stress_it_carries():
    # tangential forces only, of some sign pattern: theta_t must be the major principal direction
    # of their own Love-Weber stress sum f (x) l (f on i, l = x_i - x_j), as theta_n is for f_n
    th = np.linspace(0, np.pi, 400, endpoint=False)
    n = np.stack([np.cos(th), np.sin(th)], axis=1)
    ft = 0.3 * np.sin(2 * (th - 0.4))
    c = _contacts([[0, 1, 1.0, ft[k], *n[k], 1.0, 0.0] for k in range(th.size)])
    f_t = c.force_on_i() + c.fn[:, None] * c.normal  # drop the normal part
    sigma = np.einsum("ca,cb->ab", f_t, -c.dist[:, None] * c.normal)
    w, v = np.linalg.eigh(0.5 * (sigma + sigma.T))
    major = np.arctan2(v[1, 1], v[0, 1]) % np.pi
    r = contact_anisotropies(c, np.ones(th.size, bool))
    assert r["theta_t"] == pytest.approx(major, abs=1e-9)


def test_anisotropy_from_contact_set_uses_folded_normals():
    # the same contacts written with n or -n (i, j swapped) give the same theta mod pi
    th = np.array([0.1, 0.7, 1.3, 2.0, 2.8])
    n = np.stack([np.cos(th), np.sin(th)], axis=1)
    rows = [[0, 1, 1 + k, 0.1 * k, *(-n[k] if k % 2 else n[k]), 1.0, 0.0] for k in range(5)]
    r = contact_anisotropies(_contacts(rows), np.ones(5, bool))
    want = anisotropies(th, 1 + np.arange(5.0), -0.1 * np.arange(5.0))
    for k in ("a_c", "a_n", "a_t"):
        assert r[k] == pytest.approx(want[k])


def test_coordination_with_and_without_rattlers():
    # a braced square 0-1-2-3 (z = 3 each) and grain 4 hanging on grain 0 (a rattler)
    pos = np.array([[0, 1.0], [1, 1.0], [1, 1.5], [0, 1.5], [-1, 1.0], [5, 0.1]])
    kind = np.array([FREE] * 5 + [BOTTOM])
    p = make_particles(pos, np.full(6, 0.5), 1.0, kind=kind)
    pairs = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3), (0, 4)]
    c = _contacts([[i, j, 1, 0, 1, 0, 1, 0] for i, j in pairs])
    z, zr, frac = coordination(c, p, ControlVolume(0.5, 2.0, 10.0))
    assert z == pytest.approx(14 / 5)
    assert zr == pytest.approx(3.0)
    assert frac == pytest.approx(0.2)


def test_control_volume_thinner_than_exclusion_is_refused():
    with pytest.raises(ValueError, match="thinner than the exclusion layers"):
        control_volume(0.0, 10.0, 1.0, 20.0)
    cv = control_volume(0.0, 12.0, 1.0, 20.0)
    assert (cv.y0, cv.y1) == (5.0, 7.0)
