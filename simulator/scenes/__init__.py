"""Scenes: builders that compose only the parts a scene needs, behind one interface.

``SCENES`` maps a scene kind (the top-level ``scene:`` key of a YAML file) to the module that
declares it (a :class:`simulator.scenes.interface.Scene` named ``SCENE``). Adding a scene is one
line here. A scene never imports another scene; what they share lives below them
(:mod:`simulator.diagnostics`, :mod:`simulator.runner`, :mod:`simulator.io`,
:mod:`simulator.scenes.cost`).
"""
from __future__ import annotations

import importlib
from pathlib import Path

import yaml

from simulator.config import ConfigError
from simulator.scenes.interface import Scene

SCENES = {
    "box": "simulator.scenes.box",
    "dry_shear": "simulator.scenes.dry_shear",
    "shear_cell": "simulator.scenes.shear_cell",
}


def scene(kind: str) -> Scene:
    """The scene of a kind; refuses an unknown one, listing the known."""
    if kind not in SCENES:
        raise ConfigError(f"key 'scene' = {kind!r} is not one of {sorted(SCENES)}")
    return importlib.import_module(SCENES[kind]).SCENE


def _yaml_problem(err: yaml.YAMLError) -> str:
    """The parser's complaint on one line, with the line and column where it stopped."""
    problem = getattr(err, "problem", None) or str(err).splitlines()[0]
    mark = getattr(err, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"{problem}{where}"


def load_scene(path: str | Path):
    """(scene, validated config) from a YAML scene file; ConfigError names the file and key."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such scene file")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML: {_yaml_problem(err)}") from err
    if isinstance(data, dict) and "scene" not in data and {"cases", "results"} <= set(data):
        results = data["results"]
        raise ConfigError(
            f"{path}: a campaign configuration (snakemake --configfile), not a scene file: "
            f"check one of its cases, written by `snakemake {results}/cases/CASE/case.yaml "
            f"--cores 1 --configfile {path}` (CASE = eta<eta_f>_gd<gamma_dot>_s<sigma_s>_r<"
            f"density_ratio> of a row of {data['cases']}, e.g. eta0.1_gd2.8_s50_r2.5)")
    if not isinstance(data, dict) or "scene" not in data:
        raise ConfigError(f"{path}: missing key 'scene' (one of {sorted(SCENES)})")
    data = dict(data)
    try:
        found = scene(data.pop("scene"))
        return found, found.load(data)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from err
