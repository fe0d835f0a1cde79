# The dry limit of the campaign's DEM: plane shear without fluid at five inertial numbers, with
# the campaign's contact law (config block `material`; the cell: block `dry`); the report draws it beside the immersed
# cases. Alone: `snakemake --cores 2 dry`. The sweep lives in simulator/studies/dry_limit.py.
from simulator.studies import dry_limit

DRY = f"{RESULTS}/dry"
DRY_CASES = {dry_limit.case_name(t): t for t in dry_limit.TARGET_I}


rule dry_case:
    output:
        f"{DRY}/cases/{{dry_case}}/row.json",
    log:
        f"{DRY}/logs/{{dry_case}}.log",
    benchmark:
        f"{DRY}/benchmarks/{{dry_case}}.tsv"
    wildcard_constraints:
        dry_case="|".join(DRY_CASES),
    threads: 1
    resources:
        runtime=30,
        mem_mb=1000,
    params:
        target=lambda w: DRY_CASES[w.dry_case],
        material=config["material"],
        cell=config["dry"],
        out=lambda w: f"{DRY}/cases/{w.dry_case}",
        version=simulator.__version__,
        numba_cache=f"{RESULTS}/numba-cache",
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/dry_case.py"


rule dry:
    input:
        expand(f"{DRY}/cases/{{dry_case}}/row.json", dry_case=DRY_CASES),
    output:
        csv=report(f"{DRY}/table.csv", caption="../report/dry.rst", category="Tables"),
        nc=f"{DRY}/table.nc",
    log:
        f"{DRY}/logs/table.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/dry_table.py"
