"""Update rates for the cost estimates of ``python -m simulator check``, as measured.

``rates.json`` beside this module is written by ``python -m simulator bench rates --write
simulator/scenes/rates.json`` (:mod:`simulator.bench.rates`: one thread of the machine it ran
on, every rate with the command that measured it). A coupled step is estimated as

    t_step = t_fixed + nodes / R(d/dx),

t_fixed the step of a scene of a few grains (what does not grow with the lattice), R the coupled
update rate net of it (DEM sub-steps, move, exchange included), interpolated linearly in
log(d/dx) between the measured resolutions and held at the nearest one outside them; with the
interpolated grain boundary the step is the staircase's times the measured cost ratio. The rates
are those of the campaign's packing (Phi ~ 0.8): dilute boxes run faster, so they are
over-estimated. An estimate is an order of magnitude: machines are shared, and a slow day runs
at a third of the measured rates; ``check --time-steps`` times a case's own step instead.
"""
from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from pathlib import Path

#: written by ``python -m simulator bench rates --write simulator/scenes/rates.json``
RATES_FILE = Path(__file__).with_name("rates.json")
REMEDY = "rerun: python -m simulator bench rates --write simulator/scenes/rates.json"


@dataclass(frozen=True)
class Rates:
    """One file's rates (one core): ``fluid_mlups`` the pure fluid step, ``coupled_fixed_s``
    the fixed cost of a coupled step [s], ``coupled`` ((d/dx, net coupled MLUPS), ...) in
    increasing d/dx, ``interpolated_cost`` the interpolated boundary's step over the
    staircase's, ``particle_steps_per_s`` the DEM's free grain-steps per second."""

    fluid_mlups: float
    coupled_fixed_s: float
    coupled: tuple[tuple[float, float], ...]
    interpolated_cost: float
    particle_steps_per_s: float
    version: str
    measured_utc: str


def load(path: Path = RATES_FILE) -> Rates:
    """The rates of ``path`` (a ``bench rates`` JSON); ValueError naming the file, the entry
    and the remedy where one is missing, not positive, or from a ``--quick`` run."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as err:
        raise ValueError(f"{path}: cannot read the measured rates ({err}); {REMEDY}") from None
    if data.get("benchmark") != "rates" or data.get("quick") is not False:
        raise ValueError(f"{path}: not the output of a full `bench rates` run (benchmark "
                         f"{data.get('benchmark')!r}, quick {data.get('quick')!r}); {REMEDY}")

    def positive(name: str, value) -> float:
        if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ValueError(f"{path}: {name} = {value!r} must be a positive number; {REMEDY}")
        return float(value)

    try:
        points = sorted((positive("coupled_mlups.d_over_dx", p["d_over_dx"]),
                         positive("coupled_mlups.mlups", p["mlups"]))
                        for p in data["coupled_mlups"])
        rates = Rates(fluid_mlups=positive("fluid_mlups", data["fluid_mlups"]["value"]),
                      coupled_fixed_s=positive("coupled_step_fixed_s",
                                               data["coupled_step_fixed_s"]["value"]),
                      coupled=tuple(points),
                      interpolated_cost=positive("interpolated_cost",
                                                 data["interpolated_cost"]["value"]),
                      particle_steps_per_s=positive("particle_steps_per_s",
                                                    data["particle_steps_per_s"]["value"]),
                      version=str(data["version"]), measured_utc=str(data["measured_utc"]))
    except (KeyError, TypeError) as err:
        raise ValueError(f"{path}: entry {err} missing or malformed; {REMEDY}") from None
    if not rates.coupled:
        raise ValueError(f"{path}: coupled_mlups lists no resolution; {REMEDY}")
    return rates


@functools.lru_cache(maxsize=1)
def measured() -> Rates:
    """The package's rates (:data:`RATES_FILE`), read once."""
    return load()


def coupled_mlups(d_over_dx: float, rates: Rates | None = None) -> float:
    """R(d/dx): the net coupled rate, linear in log(d/dx) between the measured resolutions."""
    points = (rates or measured()).coupled
    if d_over_dx <= points[0][0]:
        return points[0][1]
    for (d0, r0), (d1, r1) in zip(points, points[1:]):
        if d_over_dx <= d1:
            w = math.log(d_over_dx / d0) / math.log(d1 / d0)
            return r0 + w * (r1 - r0)
    return points[-1][1]


def lattice_seconds(nodes: int, steps: int, coupled: bool, d_over_dx: float = 8.0,
                    interpolated: bool = False) -> float:
    """Estimated one-core seconds of ``steps`` lattice steps on ``nodes`` nodes (``coupled``:
    with grains of diameter ``d_over_dx`` nodes, ``interpolated``: and that boundary)."""
    r = measured()
    if coupled:
        step_s = r.coupled_fixed_s + nodes / (coupled_mlups(d_over_dx, r) * 1e6)
        return steps * step_s * (r.interpolated_cost if interpolated else 1.0)
    return nodes * steps / (r.fluid_mlups * 1e6)


def dem_seconds(grains: int, steps: int) -> float:
    """Estimated one-core seconds of ``steps`` DEM steps of ``grains`` grains."""
    return grains * steps / measured().particle_steps_per_s


def rates_text() -> str:
    """The rates an estimate used, and where they come from, for the line that prints it."""
    r = measured()
    coupled = ", ".join(f"{mlups:.3g} at d/dx {d:g}" for d, mlups in r.coupled)
    return (f"fluid {r.fluid_mlups:.3g} MLUPS, coupled {coupled} MLUPS + "
            f"{1e3 * r.coupled_fixed_s:.2g} ms per step (x {r.interpolated_cost:.3g} with the "
            f"interpolated boundary), DEM {r.particle_steps_per_s:.2g} "
            f"grain-steps/s; measured by `bench rates` with {r.version} at {r.measured_utc}, "
            f"{RATES_FILE.name}")
