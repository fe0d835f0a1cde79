# Error against run time (issue 7): `snakemake --cores 2 convergence`.
# Fluid/coupling benchmarks with known answers, and the shear cell at several d/dx, two system
# sizes and two averaging lengths (config/convergence.yaml). Results under results/convergence/.
import yaml

from simulator.studies.shear_convergence import variants

with open(f"{workflow.basedir}/config/convergence.yaml") as _stream:
    CONVERGENCE = yaml.safe_load(_stream)
validate(CONVERGENCE, "../schemas/convergence.schema.yaml")
CONVERGENCE_VARIANTS = variants(CONVERGENCE)
CONVERGENCE_DIR = f"{RESULTS}/convergence"


rule convergence_case_file:
    output:
        f"{CONVERGENCE_DIR}/cases/{{variant}}/case.yaml",
    params:
        case_file=lambda w: CONVERGENCE_VARIANTS[w.variant]["case_file"],
    wildcard_constraints:
        variant="|".join(sorted(CONVERGENCE_VARIANTS)),
    log:
        f"{RESULTS}/logs/convergence_case_file/{{variant}}.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/convergence_case_file.py"


use rule simulate as convergence_simulate with:
    input:
        rules.convergence_case_file.output,
    output:
        f"{CONVERGENCE_DIR}/cases/{{variant}}/status.json",
    wildcard_constraints:
        variant="|".join(sorted(CONVERGENCE_VARIANTS)),
    log:
        f"{RESULTS}/logs/convergence_simulate/{{variant}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/convergence_simulate/{{variant}}.tsv"
    params:
        out=lambda w: f"{CONVERGENCE_DIR}/cases/{w.variant}",
        version=simulator.__version__,
        numba_cache=f"{RESULTS}/numba-cache",


rule convergence_fluid:
    output:
        f"{CONVERGENCE_DIR}/fluid.csv",
    log:
        f"{RESULTS}/logs/convergence_fluid.log",
    benchmark:
        f"{RESULTS}/benchmarks/convergence_fluid.tsv"
    threads: 1
    params:
        version=simulator.__version__,
        numba_cache=f"{RESULTS}/numba-cache",
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/convergence_fluid.py"


rule convergence_report:
    input:
        fluid=rules.convergence_fluid.output[0],
        scatter=rules.scatter.output[0],
        statuses=expand(f"{CONVERGENCE_DIR}/cases/{{variant}}/status.json",
                        variant=sorted(CONVERGENCE_VARIANTS)),
    output:
        fluid_figure=report(f"{CONVERGENCE_DIR}/fluid_error_vs_time.png",
                            caption="../report/convergence_fluid.rst", category="Convergence"),
        shear_figure=report(f"{CONVERGENCE_DIR}/shear_cell_error_vs_time.png",
                            caption="../report/convergence_shear.rst", category="Convergence"),
        shear_table=report(f"{CONVERGENCE_DIR}/shear_cell.csv",
                           caption="../report/convergence_shear.rst", category="Convergence"),
        choice=report(f"{CONVERGENCE_DIR}/cheapest.csv",
                      caption="../report/convergence_choice.rst", category="Convergence"),
    params:
        dirs={v: f"{CONVERGENCE_DIR}/cases/{v}" for v in CONVERGENCE_VARIANTS},
        spec=CONVERGENCE,
        default_d_over_dx=SETTINGS["resolution"].d_over_dx,
    log:
        f"{RESULTS}/logs/convergence_report.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/convergence_report.py"


rule convergence:
    input:
        rules.convergence_report.output,
    localrule: True
