"""The campaign's cases: the case table, the settings every case of a campaign shares, and the
case files the workflow writes (one per case, read by ``python -m simulator run``).

The settings themselves, their kinds and defaults are the shear cell's
(:mod:`simulator.scenes.shear_cell.settings`); this module only puts a campaign together.
"""
from __future__ import annotations

import dataclasses
import enum
import typing
from pathlib import Path

import yaml

from simulator.config import ConfigError, choices, from_mapping, plain
from simulator.io import write_text
from simulator.scenes.shear_cell.settings import (KIND_DESCRIPTIONS, KIND_OF, KINDS, Case, Physical,
                                                  case_key)

#: the columns of a case table (tab-separated), in their order
CASE_COLUMNS = ("group", "eta_f", "gamma_dot", "sigma_s", "density_ratio")


def shared_settings(config: dict) -> dict:
    """The settings blocks every case of a campaign shares, from the workflow config's blocks
    ``material``, ``resolution``, ``run``, ``setup`` (each a mapping of the keys that differ from
    the defaults); errors name the key."""
    if "numerics" in config:
        numerics = config["numerics"] if isinstance(config["numerics"], dict) else {}
        moved = [f"{KIND_OF[k]}: {{{k}: ...}}" for k in sorted(numerics) if k in KIND_OF]
        raise ConfigError("config key 'numerics' was split by kind into 'material', 'resolution', "
                          "'run' and 'setup'" + (": write " + ", ".join(moved) if moved else ""))
    return {kind: from_mapping(cls, config.get(kind) or {}, f"{kind}.") for kind, cls in KINDS.items()}


def load_case_table(path, rho_f: float, d_mean: float) -> dict[str, Physical]:
    """Case table -> {case key: Physical}. A tab-separated file: a header of the
    :data:`CASE_COLUMNS` (in any order), one case per line; ``#`` starts a comment. Errors name
    the file, the line and the column (ConfigError)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"case table {path}: no such file (config key 'cases')")
    lines = [(n, line.split("#", 1)[0].rstrip("\r\n")) for n, line in
             enumerate(path.read_text().splitlines(), 1)]
    lines = [(n, line) for n, line in lines if line.strip()]
    if not lines:
        raise ConfigError(f"{path}: no header line; expected the tab-separated columns "
                          f"{list(CASE_COLUMNS)}")
    n_header, header_line = lines[0]
    header = [h.strip() for h in header_line.split("\t")]
    tabs = " (columns are separated by tabs, not spaces)" if len(header) == 1 and " " in header_line.strip() else ""
    missing = [c for c in CASE_COLUMNS if c not in header]
    unknown = [c for c in header if c not in CASE_COLUMNS]
    if missing or unknown:
        raise ConfigError(f"{path}, line {n_header} (header): missing column(s) {missing}, unknown "
                          f"{unknown}; expected {list(CASE_COLUMNS)}{tabs}")
    cases = {}
    for n, line in lines[1:]:
        cells = [c.strip() for c in line.split("\t")]
        where = f"{path}, line {n}"
        if len(cells) != len(header):
            raise ConfigError(f"{where}: {len(cells)} field(s), the header has {len(header)} "
                              "(columns are separated by tabs, not spaces)")
        row = dict(zip(header, cells))
        values = {}
        for column in CASE_COLUMNS[1:]:
            try:
                values[column] = float(row[column])
            except ValueError:
                raise ConfigError(f"{where}, column {column}: {row[column]!r} is not a number") from None
        try:
            physical = Physical(**values, rho_f=float(rho_f), d_mean=float(d_mean), group=row["group"])
        except ValueError as err:
            raise ConfigError(f"{where}: {err}") from None
        key = case_key(physical)
        if key in cases:
            raise ConfigError(f"{where}: case {key} is listed twice")
        cases[key] = physical
    return cases


def write_case_file(case: Case, path) -> None:
    """Write the case file (YAML) atomically."""
    write_text(yaml.safe_dump(case.to_mapping(), sort_keys=False), path)



def _json_type(tp) -> dict:
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return {"type": "string", "enum": choices(tp)}
    args = [a for a in typing.get_args(tp) if a is not type(None)]
    if args and len(args) < len(typing.get_args(tp)):  # Optional[...]
        inner = _json_type(args[0])
        return {**inner, "type": [inner["type"], "null"]}
    return {"type": {float: "number", int: "integer", str: "string", bool: "boolean"}[tp]}


def settings_schema() -> dict:
    """The JSON schema of the workflow config's settings blocks (``material``, ``resolution``,
    ``run``, ``setup``), from the dataclasses: ``workflow/schemas/config.schema.yaml`` holds this
    (tests/workflow/test_workflow.py checks that it does)."""
    out = {}
    for kind, cls in KINDS.items():
        hints = typing.get_type_hints(cls)
        props = {}
        for f in dataclasses.fields(cls):
            props[f.name] = {**_json_type(hints[f.name]), "default": plain(f.default),
                             "description": f.metadata["description"]}
        out[kind] = {"type": "object", "default": {}, "additionalProperties": False,
                     "description": f"{KIND_DESCRIPTIONS[kind]} of every case; omitted keys "
                                    f"take the defaults of simulator/scenes/shear_cell/settings.py",
                     "properties": props}
    return out


def update_schema_file(path) -> None:
    """Rewrite the settings blocks of the workflow schema at ``path`` from the dataclasses
    (:func:`settings_schema`), keeping the rest of the file: what to run after changing a
    setting (``python -c "from simulator.cases import update_schema_file;
    update_schema_file('workflow/schemas/config.schema.yaml')"``)."""
    path = Path(path)
    text = path.read_text()
    lines = text.splitlines(keepends=True)
    kinds = set(KINDS)
    out, skipping = [], False
    for line in lines:
        key = line[2:].split(":", 1)[0] if line.startswith("  ") and not line.startswith("   ") else None
        if key in kinds:
            if not skipping and key == next(iter(KINDS)):
                block = yaml.safe_dump({"properties": settings_schema()}, sort_keys=False, width=100)
                out.append(block.split("\n", 1)[1])
            skipping = True
            continue
        if skipping and key is not None:
            skipping = False
        if not skipping:
            out.append(line)
    write_text("".join(out), path)
