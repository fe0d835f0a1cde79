"""The tiny shear cell the scene's tests run (60 grains, d/dx = 6, at most 1.5 strains): its case
file, the command line, and what a checkpoint holds."""
import subprocess
import sys

import yaml

from simulator import runner
from simulator.scenes.shear_cell.settings import KIND_OF

TINY = {"scene": "shear_cell",
        "physical": {"eta_f": 0.1, "gamma_dot": 1.0, "sigma_s": 50.0, "density_ratio": 2.5, "group": "test"},
        "setup": {"n_grains": 60, "length_x_d": 8.0},
        "resolution": {"d_over_dx": 6.0},
        "run": {"averaging_strain": 0.6, "transient_strain": 0.2, "ramp_strain": 0.2,
                "excluded_layers": 2, "sample_strain": 0.05, "max_strain": 1.5}}


def tiny_mapping(physical=None, **settings):
    """The TINY case file's mapping with changes: ``physical`` values and settings by key (each
    goes to its kind's block)."""
    data = yaml.safe_load(yaml.safe_dump(TINY))
    data["physical"].update(physical or {})
    for key, value in settings.items():
        data.setdefault(KIND_OF.get(key, "setup"), {})[key] = value
    return data


def write_case(path, physical=None, **settings):
    path.write_text(yaml.safe_dump(tiny_mapping(physical, **settings)))
    return path


def run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "simulator", "run", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=600)


def steps_checkpointed(path) -> int:
    """Samples in the run's checkpoint so far (0 before the first; written atomically)."""
    header = runner.peek_checkpoint(path)
    return 0 if header is None else header["steps_done"]
