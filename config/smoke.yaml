# A few tiny cases that run the whole chain (simulate, aggregate, fit, report) in a few minutes.
results: results/smoke
cases: config/smoke_cases.tsv
rho_f: 1000.0
d_mean: 2.5e-3
threads: 1
setup: {n_grains: 60, length_x_d: 8.0}
resolution:
  d_over_dx: 6.0
  mach_max: 0.1          # tiny cells test the chain; the campaign's 0.03 comes from the convergence study
run:
  excluded_layers: 2
  sample_strain: 0.05
  averaging_strain: 0.6
  transient_strain: 0.2
  ramp_strain: 0.2
  max_strain: 1.5        # a tiny chain test: at most half a strain past the planned 1.0
replicates:            # two more packings of one case: the chain of the run-to-run scatter
  cases: [eta0.2_gd1_s50_r2.5]
  seeds: [1, 2]
# the cases whose pictures the report shows (every case has its snapshot.png)
gallery: [eta0.05_gd1_s50_r2.5, eta1_gd1_s50_r2.5]
resources:
  simulate_runtime_min: 10
  simulate_mem_mb: 1000
studies: false        # the studies are far too long for a smoke test
dry: {n_grains: 80, length_x_d: 6.0, strain_factor: 0.1}   # the dry chain, in seconds
fit:
  n_boot: 10
  alpha_v: null
