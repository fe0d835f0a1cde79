"""simulator.frozen.evolve: a frozen dataclass with some fields changed, without __init__."""
from dataclasses import FrozenInstanceError, dataclass

import numpy as np
import pytest

from simulator.frozen import evolve


@dataclass(frozen=True)
class Checked:
    a: np.ndarray
    b: int
    c: str = "c"

    def __post_init__(self):
        if self.b < 0:
            raise ValueError("b must be >= 0")


def test_evolve_changes_the_named_fields_and_shares_the_others():
    a = np.arange(3.0)
    old = Checked(a, 1)
    new = evolve(old, b=2)
    assert (new.b, new.c, old.b) == (2, "c", 1)
    assert new.a is a and type(new) is Checked
    with pytest.raises(FrozenInstanceError):
        new.b = 3
    assert new == Checked(a, 2)


def test_evolve_skips_post_init_and_refuses_an_unknown_field():
    """What makes it cheaper than dataclasses.replace is also what the caller answers for:
    the class's checks do not run."""
    assert evolve(Checked(np.zeros(1), 1), b=-1).b == -1
    with pytest.raises(TypeError, match="no field 'd'"):
        evolve(Checked(np.zeros(1), 1), d=0)
