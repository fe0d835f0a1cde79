# Stability study (issue 7): stiff and extreme shear cells, each run or refused, in one table.
#   snakemake --cores 2 stability
# The case list lives in simulator/studies/stability.py (CASES); a refused or failed case is a
# row of the table, not a failed job.
from simulator.studies import stability as stability_study

STABILITY = f"{RESULTS}/stability"
STABILITY_CASES = [c.name for c in stability_study.CASES]


wildcard_constraints:
    stability_case="|".join(STABILITY_CASES),


rule stability_case:
    output:
        f"{STABILITY}/cases/{{stability_case}}/row.json",
    log:
        f"{STABILITY}/logs/{{stability_case}}.log",
    benchmark:
        f"{STABILITY}/benchmarks/{{stability_case}}.tsv"
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    params:
        out=lambda w: f"{STABILITY}/cases/{w.stability_case}",
        numba_cache=f"{RESULTS}/numba-cache",
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/stability_case.py"


rule stability_table:
    input:
        expand(f"{STABILITY}/cases/{{stability_case}}/row.json", stability_case=STABILITY_CASES),
    output:
        csv=report(f"{STABILITY}/table.csv", caption="../report/stability.rst",
                   category="Stability"),
        nc=report(f"{STABILITY}/table.nc", caption="../report/stability.rst",
                  category="Stability"),
    log:
        f"{STABILITY}/logs/table.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/stability_table.py"


rule stability:
    input:
        rules.stability_table.output,
    localrule: True
