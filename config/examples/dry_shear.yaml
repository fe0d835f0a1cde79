# Dry plane shear (no fluid, no lattice) at an imposed inertial number: 150 grains, 0.6 strain.
#   python -m simulator run config/examples/dry_shear.yaml --out results/examples/dry_shear
scene: dry_shear
n_grains: 150
length_x_d: 10.0
inertial_number: 0.05
strain: 0.6
sample_strain: 0.01
