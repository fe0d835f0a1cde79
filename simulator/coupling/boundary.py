"""The grains' boundary in the fluid: which rule, and where a link meets the disk.

``bounce_back``: the halfway rule, the wall at every boundary link's midpoint (the disk seen as
the staircase of its solid nodes). ``interpolated``: the wall where the link meets the circle
of radius r_h (:func:`wall_fraction`), for the interpolated bounce-back of
:func:`simulator.coupling.owner_scan._bounce`.
"""
from __future__ import annotations

import enum
import math

from numba import njit


class Boundary(enum.Enum):
    """The grain boundaries a scene can choose (scene key ``boundary``)."""

    BOUNCE_BACK = "bounce_back"
    INTERPOLATED = "interpolated"


#: their names, as scene files and the command line give them
BOUNDARIES = tuple(b.value for b in Boundary)


def is_interpolated(boundary: str, key: str = "boundary") -> bool:
    """True for ``interpolated``, False for ``bounce_back``; anything else is refused, naming
    ``key``."""
    if boundary not in BOUNDARIES:
        raise ValueError(f"key {key!r} = {boundary!r} must be one of {BOUNDARIES}")
    return boundary == "interpolated"


@njit(inline="always", error_model="numpy")
def wall_fraction(dx, dy, ex_j, ey_j, r):
    """The fraction t of the link e_j from a fluid node at (dx, dy) from a disk's centre to
    the solid node x + e_j at which the link meets the disk's circle: the smaller root of
    |(dx, dy) + t e_j|^2 = r^2, clipped to [0, 1] (the fluid node lies outside, the solid one
    inside, so the root is in [0, 1) up to round-off)."""
    a = ex_j * ex_j + ey_j * ey_j
    b = dx * ex_j + dy * ey_j
    c = dx * dx + dy * dy - r * r
    t = (-b - math.sqrt(max(b * b - a * c, 0.0))) / a
    return min(max(t, 0.0), 1.0)
