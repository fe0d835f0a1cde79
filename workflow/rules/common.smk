# Configuration, case table and the helpers the rules share. Physics lives in simulator/.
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
