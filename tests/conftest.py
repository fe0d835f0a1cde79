"""Fixtures shared by the test packages."""
import dataclasses
import re
from pathlib import Path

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


DATA_MD = Path(__file__).resolve().parents[1] / "docs" / "data.md"


def documented_units() -> dict[str, str]:
    """name -> units of every variable docs/data.md lists (a table row ``| `name` | ... | units |``;
    a line ``Also comes as: `_a`, `_b`.`` after a table adds those suffixes to its names)."""
    units: dict[str, str] = {}
    table: list[str] = []
    for line in DATA_MD.read_text().splitlines():
        row = re.match(r"\| `([^`]+)` \|.*\| ([^|]+) \|$", line)
        if row:
            name, unit = row.group(1), row.group(2).strip()
            units[name] = unit
            table.append(name)
            continue
        if line.startswith("Also comes as:"):
            for suffix in re.findall(r"`(_\w+)`", line):
                units.update({name + suffix: units[name] for name in table})
        if not line.startswith("|"):
            table = [] if line.strip() and not line.startswith("Also") else table
    return units


@pytest.fixture(scope="session")
def documented():
    """name -> units of docs/data.md (:func:`documented_units`)."""
    return documented_units()


@pytest.fixture(scope="session")
def assert_documented(documented):
    """Check that every variable of a dataset is in docs/data.md with the units it carries."""
    units = documented

    def check(ds, where: str):
        missing, wrong = [], []
        for name, v in {**ds.data_vars, **ds.coords}.items():
            if name not in units:
                missing.append(name)
            elif units[name] != v.attrs.get("units", "–"):
                wrong.append(f"{name}: {v.attrs.get('units', '–')} written, {units[name]} documented")
        assert not missing and not wrong, (f"{where}: not in docs/data.md: {missing}; "
                                           f"units differ: {wrong}")
    return check


#: CF rules an output may break, and why: the time of a run is simulated elapsed time in
#: seconds, not a calendar time; CF's time coordinate wants "seconds since <epoch>", which would
#: make every reader decode the model time as a date.
CF_ALLOWED = ("time must be in a valid units format", "time does not have correct time units")


@pytest.fixture(scope="session")
def assert_cf_compliant(tmp_path_factory):
    """Run the IOOS compliance checker (CF-1.10) on a netCDF file; fail on any high-priority
    finding but those of CF_ALLOWED, naming them."""
    import json

    from compliance_checker.runner import CheckSuite, ComplianceChecker

    CheckSuite.load_all_available_checkers()
    out_dir = tmp_path_factory.mktemp("cf")

    def check(path):
        report = out_dir / (Path(path).name + ".json")
        ComplianceChecker.run_checker(str(path), ["cf:1.10"], 0, "normal",
                                      output_filename=str(report), output_format="json")
        result = json.loads(report.read_text())["cf:1.10"]
        high = [msg for item in result["all_priorities"] if item["weight"] == 3
                for msg in item["msgs"] if not msg.startswith(CF_ALLOWED)]
        assert not high, f"{path}: CF-1.10 errors {high}"
    return check
