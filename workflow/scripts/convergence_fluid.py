import os

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.abspath(snakemake.params.numba_cache))

import pandas as pd  # noqa: E402

from simulator.analysis.convergence_figures import write_table  # noqa: E402
from simulator.studies import fluid_convergence  # noqa: E402
from simulator.threads import RULE_THREADS, use_threads  # noqa: E402

use_threads(snakemake.threads, name=RULE_THREADS)
with open(snakemake.log[0], "w") as log:
    rows = []
    for name in fluid_convergence.BENCHMARKS:
        rows += fluid_convergence.run_benchmark(name, progress=lambda m: print(m, file=log, flush=True))
    write_table(pd.DataFrame(rows), snakemake.output[0])
