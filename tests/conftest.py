"""Fixtures shared by the test packages."""
import dataclasses

import pytest

from simulator import units


@pytest.fixture
def without_stress_bound(monkeypatch):
    """Plan lattices without the confining-stress bound (units.CONFINING_STRESS_MAX): it
    shrinks dt where sigma_s/(rho c_s^2) > 0.05, which also keeps cases in the window that
    other bounds or guards are tested on, and is itself tested by turning it off."""
    planned = units.fluid_lattice

    def unbounded(**kw):
        kw["window"] = dataclasses.replace(kw["window"], confining_stress_max=1e9)
        return planned(**kw)

    monkeypatch.setattr(units, "fluid_lattice", unbounded)
