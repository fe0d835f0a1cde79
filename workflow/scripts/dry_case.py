import os

# Numba's on-disk cache, shared by all jobs; set before the simulator imports numba.
os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(snakemake.params.numba_cache))

from simulator.studies.dry_limit import run_job  # noqa: E402

run_job(snakemake.params.target, dict(snakemake.params.material), dict(snakemake.params.cell),
        snakemake.params.out, snakemake.output[0], snakemake.log[0], threads=snakemake.threads)
