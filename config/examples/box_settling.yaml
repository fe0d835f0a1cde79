# One disk settling under gravity in a box of fluid between walls (the coupled box scene).
#   python -m simulator run config/examples/box_settling.yaml --out results/examples/box_settling
scene: box
nx: 64
ny: 96
dx: 1.25e-4
y: walls
nu: 1.0e-5
tau: 0.8
gravity: [0.0, -0.1]
grains:
  - {x: 4.0e-3, y: 9.0e-3, radius: 1.0e-3, density: 2000.0}
duration: 0.2
sample_every: 0.01
