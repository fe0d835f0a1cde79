"""The paper's numbers and laws (simulator.rheology), against values worked by hand."""
import numpy as np
import pytest

from simulator import rheology


def test_inertial_and_viscous_numbers_of_a_case_and_their_guards():
    # gamma_dot 2 s-1, d 2.5 mm, rho_s 2500 kg m-3, sigma_n 100 Pa: I = 2 x 2.5e-3 x 5 = 0.025
    assert rheology.inertial_number(2.0, 100.0, 2.5e-3, 2500.0) == pytest.approx(0.025)
    assert rheology.inertial_number(-2.0, 100.0, 2.5e-3, 2500.0) == pytest.approx(0.025)
    assert rheology.viscous_number(2.0, 100.0, 0.1) == pytest.approx(2e-3)
    assert rheology.stokes_number(0.025, 2e-3) == pytest.approx(0.3125)
    # an unloaded packing has no I or Iv, the dry limit no finite St: NaN, never a crash
    assert np.isnan(rheology.inertial_number(2.0, 0.0, 2.5e-3, 2500.0))
    assert np.isnan(rheology.viscous_number(2.0, -1.0, 0.1))
    assert np.isnan(rheology.stokes_number(0.025, 0.0))
    np.testing.assert_array_equal(np.isnan(rheology.inertial_number([1.0, 1.0], [50.0, 0.0], 1e-3, 1e3)),
                                  [False, True])


def test_the_shear_rate_at_an_inertial_number_inverts_it():
    g = rheology.shear_rate_at_inertial_number(0.025, 100.0, 2.5e-3, 2500.0)
    assert g == pytest.approx(2.0)


def test_eq3_inverted_and_eq8():
    phi = rheology.phi_of_Im(0.1, 0.81, 0.75)
    assert rheology.Im_of_phi(phi, 0.81, 0.75) == pytest.approx(0.1)
    assert rheology.mu_from_anisotropies(0.1, 0.3, 0.2) == pytest.approx(0.3)
