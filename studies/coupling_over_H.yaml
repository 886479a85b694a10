# Study 1: what accuracy costs on the seed case — explicit serial staggered (with and
# without its structural predictor), sub-cycled, parallel and implicit coupling over the coupling
# step H, against a finer implicit run. Run one at a time (the default -j 1): the wall times are
# the point.
#   cosim study studies/coupling_over_H.yaml
name: coupling_over_H
description: explicit vs sub-cycled vs implicit coupling on the seed case over H (paper Fig. 4, eq. (28))
scenario: ../scenarios/seed_piston.yaml      # 500 particles, 30 ms, the structure FMU's defaults
axes:
  - name: scheme
    cases:
      - {label: CSS, set: {coupling.strategy: serial_staggered, coupling.predictor: none}}
      - {label: CSS + P2, set: {coupling.strategy: serial_staggered, coupling.predictor: second_order}}
      - {label: sub-cycled 4 + P2, set: {coupling.strategy: subcycled, coupling.fluid_substeps: 4,
                                         coupling.predictor: second_order}}
      - {label: parallel + P2, set: {coupling.strategy: parallel, coupling.predictor: second_order}}
      - {label: implicit, set: {coupling.strategy: implicit, coupling.predictor: second_order}}
  - key: coupling.step
    values: [1.2e-4, 6.0e-5, 3.0e-5, 1.5e-5, 7.5e-6]
repeats: 3
reference:
  run:
    name: implicit H = 1.875e-6
    set: {coupling.strategy: implicit, coupling.predictor: second_order, coupling.step: 1.875e-6}
analysis:
  refine: coupling.step
  errors: [piston_max, piston_l2, interface_energy]
