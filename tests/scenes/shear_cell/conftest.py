"""The tiny case's uninterrupted run, shared by the modules that compare with it."""
import pytest

from .tiny import run, write_case


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    root = tmp_path_factory.mktemp("shear_cell")
    case = write_case(root / "case.yaml")
    proc = run(case, "--out", root / "out")
    assert proc.returncode == 0, proc.stderr
    return root
