# Error against run time of the shear cell (issue 7): `snakemake --cores 2 convergence`.
# Validated by workflow/schemas/convergence.schema.yaml; results under results/convergence/.
# Two representative cases: an inertial water case (I^2 >> 2 Iv) and a viscous one (2 Iv > I^2).
# Water is at 0.56 s-1 and 20 Pa so that d/dx = 6 runs: at 1.4 s-1 tau is 0.5053 at d/dx = 6
# and the density guard stops it after ~1500 steps (tau - 1/2 grows like d/dx at fixed Mach).
cases:
  inertial: {eta_f: 1.0e-3, gamma_dot: 0.56, sigma_s: 20.0, density_ratio: 2.5}
  viscous: {eta_f: 0.1, gamma_dot: 2.8, sigma_s: 50.0, density_ratio: 2.5}
d_over_dx: [6, 8, 12, 16]
# Each level with both grain boundaries (halfway bounce-back, the campaign's default, and the
# interpolated one), each boundary a series of its own; the report compares them at each level.
boundaries: [bounce_back, interpolated]
# Two system sizes of the same height (~20 d of grains): the cell length along the flow doubles.
sizes:
  small: {setup: {n_grains: 120, length_x_d: 6.0}}
  large: {setup: {n_grains: 200, length_x_d: 10.0}}
# Settings common to every run, by kind (keys and defaults: simulator/scenes/shear_cell/settings.py);
# the short averaging is the first half of the steady window.
# mach_max 0.03 for every level, so that only d/dx changes: measured on the water case, the
# density guard stops it at d/dx = 6 after ~4700 steps at the default 0.1 and at d/dx = 16
# after ~6400 steps at 0.05 (grains near the moving walls outrun the wall speed the Mach
# bound is planned for); at 0.03 it runs.
# Every level runs as a campaign case does: at least 4.5 strains, then on until steady (up to
# run.max_strain = 30), so that levels are compared in steady state. At a fixed 4.5 strains
# 14 of the 16 runs failed the steady test (sigma_n and the wall height still drifting) and the
# finer levels, slower to settle, showed a spurious Phi offset: water, 200 grains, d/dx = 16 gave
# Phi = 0.8032 at 4.5 strains but 0.8126 +- 0.0010 once steady (7.5 strains), against
# 0.8106 +- 0.0007 at d/dx = 8 (steady at 5 strains).
settings:
  run: {ramp_strain: 0.5, transient_strain: 1.0, averaging_strain: 3.0}
  resolution: {mach_max: 0.03}
