import pandas as pd

from simulator.analysis import convergence_figures as cf
from simulator.analysis.scatter import floor, open_scatter
from simulator.studies import shear_convergence as sc

with open(snakemake.log[0], "w") as log:
    fluid = pd.read_csv(snakemake.input.fluid)
    cf.fluid_figure(fluid, snakemake.output.fluid_figure)
    scatter = floor(open_scatter(snakemake.input.scatter))
    print(f"run-to-run scatter: {scatter.source}", file=log)
    assessed = sc.assess(sc.collect(snakemake.params.dirs, snakemake.params.spec), scatter)
    cf.write_table(assessed, snakemake.output.shear_table)
    cf.shear_figure(assessed, snakemake.output.shear_figure)
    choice = sc.cheapest_unresolved(assessed, snakemake.params.default_d_over_dx)
    cf.write_table(choice, snakemake.output.choice)
    print(choice.to_string(), file=log)
