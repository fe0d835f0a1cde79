import os

# Numba's on-disk cache, shared by all jobs (kernels live in the package, so they are cacheable);
# set before the simulator imports numba.
os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(snakemake.params.numba_cache))

from simulator.cli import simulate_job  # noqa: E402

# the status a lost result made untrue (common.smk: stale_statuses), replaced by this run's
stale = os.path.join(snakemake.params.out, snakemake.params.stale_status)
if os.path.exists(stale):
    os.remove(stale)

simulate_job(snakemake.input[0], snakemake.params.out, snakemake.output[0], snakemake.log[0],
             threads=snakemake.threads)
