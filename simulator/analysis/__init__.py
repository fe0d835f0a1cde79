"""Cases -> campaign dataset, αv and the fits of eqs. (2), (3), (6), (7), the report's figures.

- :mod:`.layout`   the per-case steady.nc layout (names, units) the aggregator reads
- :mod:`.campaign` aggregate steady.nc files and failure records -> campaign.nc
- :mod:`.lsq`      weighted variable-projection least squares for those laws
- :mod:`.fits`     αv, fits with covariance and bootstrap errors, collapse residuals -> fits.nc
- :mod:`.figures`  Figs. 2-6 and the tables of the report

The paper's numbers and laws, eqs. (1)-(3), (6)-(8), are those of :mod:`simulator.rheology`.
"""
