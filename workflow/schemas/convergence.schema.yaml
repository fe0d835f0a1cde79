$schema: https://json-schema.org/draft/2020-12/schema
description: The shear-cell convergence study (config/convergence.yaml), `snakemake convergence`.
type: object
additionalProperties: false
required: [cases, d_over_dx, sizes]
properties:
  cases:
    type: object
    description: case name -> physical values (eta_f [Pa s], gamma_dot [s-1], sigma_s [Pa],
      density_ratio [1]), as in a case file
    minProperties: 1
    additionalProperties:
      type: object
  d_over_dx:
    type: array
    description: resolutions d/dx to run, at least three for the Richardson estimate
    minItems: 3
    items: {type: number, exclusiveMinimum: 0}
  boundaries:
    type: array
    description: the grains' boundaries to run each level with (bounce_back, interpolated;
      simulator/coupling/boundary.py), each a series of its own; default [bounce_back]
    minItems: 1
    uniqueItems: true
    items: {enum: [bounce_back, interpolated]}
  sizes:
    type: object
    description: system-size name -> settings blocks of a case file (e.g. setup with n_grains,
      length_x_d)
    minProperties: 1
    additionalProperties:
      type: object
  settings:
    type: object
    default: {}
    additionalProperties: false
    description: settings blocks common to every run (keys of simulator/scenes/shear_cell/settings.py)
    properties:
      material: {type: object}
      resolution: {type: object}
      run: {type: object}
      setup: {type: object}
