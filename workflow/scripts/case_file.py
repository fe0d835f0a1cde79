from simulator.cases import write_case_file
from simulator.scenes.shear_cell.settings import Case

with open(snakemake.log[0], "w") as log:
    write_case_file(Case(snakemake.params.physical, **snakemake.params.settings), snakemake.output[0])
    print(f"wrote {snakemake.output[0]}", file=log)
