# Run-to-run scatter: a few cases of the table again from other packings (setup.seed), so that
# the fits add the scatter of the numerics in use to every case's errors
# (simulator/analysis/scatter.py). The cases and seeds: config key `replicates` (common.smk).
import dataclasses


rule replicate_case_file:
    output:
        f"{RESULTS}/replicates/{{case}}/seed{{seed}}/case.yaml",
    params:
        physical=lambda w: CASES[w.case],
        settings=lambda w: {**SETTINGS, "setup": dataclasses.replace(SETTINGS["setup"],
                                                                     seed=int(w.seed))},
    wildcard_constraints:
        seed=r"\d+",
    log:
        f"{RESULTS}/logs/replicate_case_file/{{case}}_seed{{seed}}.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/case_file.py"


use rule simulate as replicate_simulate with:
    input:
        rules.replicate_case_file.output,
    output:
        f"{RESULTS}/replicates/{{case}}/seed{{seed}}/status.json",
    wildcard_constraints:
        seed=r"\d+",
    log:
        f"{RESULTS}/logs/replicate_simulate/{{case}}_seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/replicate_simulate/{{case}}_seed{{seed}}.tsv"
    params:
        out=lambda w: replicate_dir(w.case, w.seed),
        version=simulator.__version__,
        numba_cache=f"{RESULTS}/numba-cache",
        stale_status=STALE_STATUS,


rule scatter:
    input:
        [f"{case_dir(c)}/status.json" for c in REPLICATE_CASES],
        [f"{replicate_dir(c, s)}/status.json" for c in REPLICATE_CASES for s in REPLICATE_SEEDS],
    output:
        f"{RESULTS}/scatter.nc",
    params:
        groups={c: [f"{case_dir(c)}/status.json"] + [f"{replicate_dir(c, s)}/status.json"
                                                       for s in REPLICATE_SEEDS]
                for c in REPLICATE_CASES},
    log:
        f"{RESULTS}/logs/scatter.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/scatter.py"
