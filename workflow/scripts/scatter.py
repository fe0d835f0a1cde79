from simulator.analysis.scatter import run_to_run_scatter, write_scatter

write_scatter(run_to_run_scatter(snakemake.params.groups), snakemake.output[0])
