"""A frozen dataclass with some fields changed, for the states a step rebuilds every step.

``dataclasses.replace`` builds the copy through ``__init__``: one frozen ``__setattr__`` per
field and the class's ``__post_init__`` checks, a cost a coupled step paid several times per
step (benchmarks/coupled.md, "The step's fixed cost").
:func:`evolve` copies the instance's fields and sets the changed ones, without ``__init__``:
for a step's own updates, whose new values have the shapes and types the checks were made
for (the caller's responsibility); anything built from user input goes through the class.
"""
from __future__ import annotations

from typing import TypeVar

T = TypeVar("T")


def evolve(obj: T, **changes) -> T:
    """A copy of the dataclass instance ``obj`` with ``changes`` (field names) set; the
    other fields are shared, not copied, as with ``dataclasses.replace``. An unknown name
    raises TypeError, as ``replace`` does."""
    fields = type(obj).__dataclass_fields__
    for name in changes:
        if name not in fields:
            raise TypeError(f"{type(obj).__name__} has no field {name!r}")
    new = object.__new__(type(obj))
    new.__dict__.update(obj.__dict__)
    new.__dict__.update(changes)
    return new


__all__ = ["evolve"]
