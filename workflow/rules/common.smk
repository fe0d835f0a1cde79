# Configuration, case table and the helpers the rules share. Physics lives in simulator/.
import json
import os
import sys

import jsonschema
import yaml
from snakemake.utils import validate

import simulator
from simulator.cases import load_case_table, shared_settings
from simulator.config import ConfigError


def typed_scalars(value):
    """Config values as YAML scalars: `--config studies=false 'resolution={gap_d: 0.25}'` hands
    'false' and the values inside the mapping over as strings ('0.25'), which the schema would
    refuse ('not of type number'). Only strings that read as a number or true/false change; a
    --configfile is typed already."""
    if isinstance(value, dict):
        return {k: typed_scalars(v) for k, v in value.items()}
    if isinstance(value, str):
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            return value
        return parsed if isinstance(parsed, (bool, int, float)) else value
    return value


def refuse(message):
    """End the workflow before any job with one line (exit status 2, as the simulator's refusals)."""
    print(f"refused: {message}", file=sys.stderr)
    sys.exit(2)


def schema_error(config, schema_path):
    """The first place where ``config`` breaks the schema, as one line: the key path, its value
    and what is allowed (Snakemake's own validation prints the whole schema)."""
    with open(schema_path) as fh:
        schema = yaml.safe_load(fh)
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(config),
                    key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
    if not errors:
        return None
    err = errors[0]
    key = ".".join(map(str, err.absolute_path))
    if err.validator == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        unexpected = sorted(set(err.instance) - set(allowed))
        path = f"{key}.{unexpected[0]}" if key else unexpected[0]
        of = f" of {key!r}" if key else ""
        return f"unknown config key {path!r}; allowed keys{of}: {allowed}"
    if err.validator == "enum":
        return f"config key {key!r} = {err.instance!r}: expected one of {err.validator_value}"
    if err.validator == "type":
        return f"config key {key!r} = {err.instance!r}: expected a {err.validator_value}"
    return f"config key {key!r}: {err.message}"


SCHEMA = os.path.join(workflow.basedir, "workflow", "schemas", "config.schema.yaml")
config.update(typed_scalars(dict(config)))
try:
    SETTINGS = shared_settings(config)  # first: names a former key ('numerics') and its new place
    _problem = schema_error(config, SCHEMA)
    if _problem:
        raise ConfigError(_problem)
    validate(config, "../schemas/config.schema.yaml")  # fills in the schema's defaults
    RESULTS = config["results"]
    CASES = load_case_table(config["cases"], config["rho_f"], config["d_mean"])
    _unknown = [c for c in config["gallery"] if c not in CASES]
    if _unknown:
        raise ConfigError(f"config key 'gallery': {_unknown} are not cases of {config['cases']} "
                          f"(write case keys such as {sorted(CASES)[0]})")
    REPLICATE_SEEDS = [int(s) for s in config["replicates"]["seeds"]]
    REPLICATE_CASES = list(config["replicates"]["cases"])
    _unknown = [c for c in REPLICATE_CASES if c not in CASES]
    if _unknown:
        raise ConfigError(f"config key 'replicates.cases': {_unknown} are not cases of "
                          f"{config['cases']} (write case keys such as {sorted(CASES)[0]})")
    if SETTINGS["setup"].seed in REPLICATE_SEEDS or len(set(REPLICATE_SEEDS)) != len(REPLICATE_SEEDS):
        raise ConfigError(f"config key 'replicates.seeds' = {REPLICATE_SEEDS} must be distinct and "
                          f"differ from the campaign's own seed setup.seed = {SETTINGS['setup'].seed}")
except ConfigError as err:
    refuse(err)


wildcard_constraints:
    case="|".join(sorted(CASES)),


def case_dir(case):
    return f"{RESULTS}/cases/{case}"


def replicate_dir(case, seed):
    return f"{RESULTS}/replicates/{case}/seed{seed}"


def caption(name):
    """The caption of report item ``name`` that the report rule fills from its template
    workflow/report/<name>.rst (absolute: Snakemake looks beside the rule file otherwise)."""
    return os.path.abspath(f"{RESULTS}/report/captions/{name}.rst")


#: the results of a case that its status.json vouches for when it says "ok"
CASE_RESULTS = ("steady.nc", "timeseries.nc")


STALE_STATUS = "status.stale.json"


def stale_statuses():
    """status.json files that say "ok" while a result of their case (CASE_RESULTS) is gone.

    Snakemake has no optional outputs, and a refused or failed case writes no results, so the
    results are not declared outputs of `simulate`. A status that says ok without them is no
    longer true: it is moved aside (to STALE_STATUS, which the rerun removes), so that the case
    reruns with everything downstream, in a dry run's plan too."""
    folders = [*map(case_dir, CASES),
               *(replicate_dir(c, s) for c in REPLICATE_CASES for s in REPLICATE_SEEDS)]
    stale = {}
    for folder in folders:
        status = os.path.join(folder, "status.json")
        try:
            with open(status) as fh:
                ok = json.load(fh).get("status") == "ok"
        except (OSError, ValueError):
            continue
        missing = [n for n in CASE_RESULTS if not os.path.exists(os.path.join(folder, n))]
        if ok and missing:
            stale[folder] = missing
    return stale


for _folder, _missing in sorted(stale_statuses().items()):
    os.replace(os.path.join(_folder, "status.json"), os.path.join(_folder, STALE_STATUS))
    print(f"{_folder}/status.json said ok but {', '.join(_missing)} is gone: moved it to "
          f"{STALE_STATUS}, so its case reruns", file=sys.stderr)
