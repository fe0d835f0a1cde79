from simulator.cases import write_case_file
from simulator.scenes.shear_cell.settings import case_from_mapping

with open(snakemake.log[0], "w") as log:
    mapping = {k: v for k, v in snakemake.params.case_file.items() if k != "scene"}
    write_case_file(case_from_mapping(mapping), snakemake.output[0])
    print(f"wrote {snakemake.output[0]}", file=log)
