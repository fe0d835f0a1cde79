rule case_file:
    output:
        f"{RESULTS}/cases/{{case}}/case.yaml",
    params:
        physical=lambda w: CASES[w.case],
        settings=SETTINGS,
    log:
        f"{RESULTS}/logs/case_file/{{case}}.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/case_file.py"


rule simulate:
    input:
        rules.case_file.output,
    output:
        f"{RESULTS}/cases/{{case}}/status.json",
    log:
        f"{RESULTS}/logs/simulate/{{case}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/simulate/{{case}}.tsv"
    threads: config["threads"]
    resources:
        runtime=config["resources"]["simulate_runtime_min"],
        mem_mb=config["resources"]["simulate_mem_mb"],
    params:
        out=lambda w: case_dir(w.case),
        version=simulator.__version__,
        numba_cache=f"{RESULTS}/numba-cache",
        stale_status=STALE_STATUS,
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/simulate.py"
