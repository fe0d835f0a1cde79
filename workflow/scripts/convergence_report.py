import pandas as pd

from simulator.analysis import convergence_figures as cf
from simulator.studies import shear_convergence as sc

with open(snakemake.log[0], "w") as log:
    fluid = pd.read_csv(snakemake.input.fluid)
    cf.fluid_figure(fluid, snakemake.output.fluid_figure)
    assessed = sc.assess(sc.collect(snakemake.params.dirs, snakemake.params.spec))
    cf.write_table(assessed, snakemake.output.shear_table)
    cf.shear_figure(assessed, snakemake.output.shear_figure)
    choice = sc.cheapest_unresolved(assessed)
    cf.write_table(choice, snakemake.output.choice)
    print(choice.to_string(), file=log)
