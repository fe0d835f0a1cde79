rule fit:
    input:
        campaign=rules.aggregate.output[0],
        scatter=rules.scatter.output[0],
    output:
        nc=f"{RESULTS}/fits.nc",
        csv=f"{RESULTS}/fits.csv",
    log:
        f"{RESULTS}/logs/fit.log",
    params:
        n_boot=config["fit"]["n_boot"],
        alpha_v=config["fit"]["alpha_v"],
        accept_quasi_steady=config["fit"].get("accept_quasi_steady", False),
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/fit.py"
