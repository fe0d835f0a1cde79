"""Exact disk areas in a band, velocity profile fit."""
import numpy as np
import pytest

from simulator.dem.particles import make_particles
from simulator.diagnostics.packing import ControlVolume, disk_area_in_band, packing_fraction
from simulator.diagnostics.profile import fit_shear_rate, velocity_profile


def _cap(r, h):
    """Area of a circular cap of height h (textbook formula, independent of the code's)."""
    return r * r * np.arccos((r - h) / r) - (r - h) * np.sqrt(2 * r * h - h * h)


def test_disk_area_in_band_exact():
    r = 0.7
    a = disk_area_in_band(np.array([5.0, 0.0, 0.35, 10.0]), np.full(4, r), 0.0, 9.0)
    np.testing.assert_allclose(a, [np.pi * r * r, np.pi * r * r / 2,
                                   np.pi * r * r - _cap(r, r - 0.35), 0.0], rtol=1e-13)
    # a disk larger than a thin band: band of width w through its centre
    w = 0.2
    strip = disk_area_in_band(np.array([0.0]), np.array([r]), -w / 2, w / 2)[0]
    assert strip == pytest.approx(np.pi * r * r - 2 * _cap(r, r - w / 2), rel=1e-13)


def test_packing_fraction_of_cut_disks():
    pos = np.array([[1.0, 0.0], [3.0, 1.0], [5.0, 2.0]])
    p = make_particles(pos, np.full(3, 0.5), 1.0)
    cv = ControlVolume(0.0, 2.0, 6.0)
    # half disk + whole disk + half disk = 2 disks of area pi/4
    assert packing_fraction(p, cv) == pytest.approx(2 * np.pi * 0.25 / 12.0, rel=1e-13)


def test_linear_profile_fit():
    rng = np.random.default_rng(0)
    y = rng.uniform(0, 10, 500)
    pos = np.stack([rng.uniform(0, 10, 500), y], axis=1)
    vel = np.stack([3.0 * y + 1.0, np.zeros(500)], axis=1)
    p = make_particles(pos, np.full(500, 0.1), 1.0, vel=vel)
    yc, u = velocity_profile(p, np.linspace(0, 10, 11))
    g, u0, r2 = fit_shear_rate(yc, u)
    # slice means of a linear field are linear in the slice mean height, not the slice centre:
    # the fit is exact only to the scatter of grain heights within a slice
    assert g == pytest.approx(3.0, rel=0.02)
    assert r2 > 0.999
    vel[:, 0] = np.where(y < 5, 0.0, 3.0 * (y - 5))  # a kinked profile is visibly not linear
    g, u0, r2 = fit_shear_rate(*velocity_profile(make_particles(pos, np.full(500, 0.1), 1.0,
                                                                vel=vel), np.linspace(0, 10, 11)))
    assert r2 < 0.95
