# Flow through a square array of fixed disks (solid fraction 0.1) under a body force: the box
# scene without DEM, the grains' boundary on their exact circles, and the permeability it
# measures (timeseries.nc: permeability, against L^2 / K of Sangani & Acrivos 1982, K ~ 24.8).
#   python -m simulator run config/examples/fixed_array.yaml --out results/examples/fixed_array
scene: box
nx: 44
ny: 44
dx: 1.0e-4
y: periodic
nu: 1.0e-6
tau: 1.0
u_max: 1.0e-4
body_force: [2.77e-4, 0.0]
boundary: interpolated
grains:
  - {x: 1.1e-3, y: 1.1e-3, radius: 4.925e-4, density: 2500.0, motion: fixed}
  - {x: 3.3e-3, y: 1.1e-3, radius: 4.925e-4, density: 2500.0, motion: fixed}
  - {x: 1.1e-3, y: 3.3e-3, radius: 4.925e-4, density: 2500.0, motion: fixed}
  - {x: 3.3e-3, y: 3.3e-3, radius: 4.925e-4, density: 2500.0, motion: fixed}
duration: 10.0
sample_every: 1.0
