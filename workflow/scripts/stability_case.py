import os

# Numba's on-disk cache, shared by all jobs; set before the simulator imports numba.
os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(snakemake.params.numba_cache))

from simulator.studies.stability import run_job  # noqa: E402

run_job(snakemake.wildcards.stability_case, snakemake.params.out, snakemake.output[0],
        snakemake.log[0], threads=snakemake.threads)
