from simulator.analysis.campaign import open_campaign
from simulator.analysis.fits import fit_campaign_or_fixed_alpha, tidy_table, write_fits
from simulator.analysis.scatter import floor, open_scatter
from simulator.io import write_text

fits = fit_campaign_or_fixed_alpha(open_campaign(snakemake.input.campaign),
                                   alpha_v=snakemake.params.alpha_v, n_boot=snakemake.params.n_boot,
                                   floor=floor(open_scatter(snakemake.input.scatter)),
                                   accept_quasi_steady=snakemake.params.accept_quasi_steady)
write_fits(fits, snakemake.output.nc)
write_text(tidy_table(fits), snakemake.output.csv)
