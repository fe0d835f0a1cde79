# The default campaign at the paper's resolution (Amarsid et al. 2017, Sec. II: 1253 grains,
# lattice step < 0.03 d, i.e. d/dx > 33.3), for a cluster:
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml
# Far beyond a 2-core machine: the paper spent about 1e5 CPU hours on its campaign.
# Keys and defaults: workflow/schemas/config.schema.yaml; omitted settings take the defaults of
# simulator/scenes/shear_cell/settings.py.
# Cost of one case: write its case file (snakemake --configfile config/paper.yaml
# results/paper/cases/<case>/case.yaml), then python -m simulator check on it (with
# --time-steps 1000 --threads T it times the case's own step where it runs); the most viscous
# (eta2.5_gd1.4_s50_r2.5: 680 x 3055 nodes, tau at its bound 5, 2.3e6 steps for 10.5 strains)
# comes to ~8e4 one-core seconds at the rates check reads (simulator/scenes/rates.json), up to
# ~2.4e5 if it runs to 30 strains (timed on one thread: 8.4e4 and 2.4e5, 57 MLUPS; the viscous
# eta0.1_gd2.8_s50_r2.5 4.1e4 planned, 50 MLUPS: benchmarks/README.md, "The rates check
# estimates from").
# Before a campaign, the ladder (config/ladder.yaml, snakemake ladder) measures how mu, Phi and
# alpha_v move from d/dx = 8 toward 34 with the paper's one-node gap, at a few cases.
results: results/paper
cases: config/paper_cases.tsv   # water up to 5.6 s-1 (the default table stops at 0.56);
# its 18 water cases above 1.1 s-1 are refused at d/dx = 34 (tau below tau_min at the Mach
# bounds: python -m simulator check names d/dx >= 41 for 1.4 s-1, >= 82 for 2.8, >= 167 for 5.6)
rho_f: 1000.0
d_mean: 2.5e-3
threads: 4                     # Numba threads per case = --cpus-per-task of its SLURM job
setup:
  n_grains: 1253
  length_x_d: 20.0             # not given by the paper
resolution:
  d_over_dx: 34.0
  # The paper adds "at least one fluid node" between touching grains: one node is its
  # narrowest reading. alpha_v grows as the gap shrinks (README, "alpha_v and the gap"):
  # measured at d/dx = 8 it reaches the paper's 2.0 near gap_d = 0.1 (3 nodes here), so run
  # a second campaign with --config results=results/paper_gap0.1 'resolution={gap_d: 0.1}'.
  gap_d: 0.03
run:
  transient_strain: 2.0
  averaging_strain: 8.0
  excluded_layers: 5           # the paper's control volume: five layers off each wall
replicates:                   # one viscous case from four more packings
  cases: [eta0.1_gd2.8_s50_r2.5]
  seeds: [1, 2, 3, 4]
# the cases whose pictures the report shows (every case has its snapshot.png)
gallery: [eta0.001_gd5.6_s50_r2.5, eta0.5_gd1.1_s50_r2.5]
resources:
  simulate_runtime_min: 4320   # 3 days: a guess, not a measurement; see the README
  simulate_mem_mb: 4000        # a 1.9 M-node lattice: well under 1 GB
studies: false        # the studies run with the default config
fit:
  n_boot: 200
  alpha_v: null
