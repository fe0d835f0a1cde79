# Configuration, case table and the helpers the rules share. Physics lives in simulator/.
import os

import yaml
from snakemake.utils import validate

import simulator
from simulator.cases import load_case_table, shared_settings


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


config.update(typed_scalars(dict(config)))
SETTINGS = shared_settings(config)  # first: names a former key ('numerics') and its new place
validate(config, "../schemas/config.schema.yaml")

RESULTS = config["results"]
CASES = load_case_table(config["cases"], config["rho_f"], config["d_mean"])


wildcard_constraints:
    case="|".join(sorted(CASES)),


def case_dir(case):
    return f"{RESULTS}/cases/{case}"


_unknown = [c for c in config["gallery"] if c not in CASES]
if _unknown:
    raise ValueError(f"config key gallery: {_unknown} are not cases of {config['cases']}")

REPLICATE_SEEDS = [int(s) for s in config["replicates"]["seeds"]]
REPLICATE_CASES = list(config["replicates"]["cases"])
_unknown = [c for c in REPLICATE_CASES if c not in CASES]
if _unknown:
    raise ValueError(f"config key replicates.cases: {_unknown} are not cases of {config['cases']} "
                     f"(write case keys such as {sorted(CASES)[0]})")
if SETTINGS["setup"].seed in REPLICATE_SEEDS or len(set(REPLICATE_SEEDS)) != len(REPLICATE_SEEDS):
    raise ValueError(f"config key replicates.seeds = {REPLICATE_SEEDS} must be distinct and differ "
                     f"from the campaign's own seed setup.seed = {SETTINGS['setup'].seed}")


def replicate_dir(case, seed):
    return f"{RESULTS}/replicates/{case}/seed{seed}"


def caption(name):
    """The caption of report item ``name`` that the report rule fills from its template
    workflow/report/<name>.rst (absolute: Snakemake looks beside the rule file otherwise)."""
    return os.path.abspath(f"{RESULTS}/report/captions/{name}.rst")
