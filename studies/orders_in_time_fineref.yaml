# Study 3c: the runs of orders_in_time.yaml (all from the run cache) against a 4x finer
# reference, H = 4.6875e-7 s: below the fluid's CFL step (~7e-7 s), so in the reference the fluid
# steps at H instead of its CFL step. Every run then also carries the fluid's own time-integration
# error at its CFL step, which no coupling step removes: a floor under the errors.
#   cosim study studies/orders_in_time_fineref.yaml
name: orders_in_time_fineref
description: observed orders in H of each coupling strategy, against an implicit run at H = 4.6875e-7
scenario: ../scenarios/seed_piston.yaml
set: {structure.parameters.max_step: 1.0e-6}
axes:
  - name: scheme
    cases:
      - {label: CSS, set: {coupling.strategy: serial_staggered, coupling.predictor: none}}
      - {label: CSS + P1, set: {coupling.strategy: serial_staggered, coupling.predictor: first_order}}
      - {label: CSS + P2, set: {coupling.strategy: serial_staggered, coupling.predictor: second_order}}
      - {label: parallel, set: {coupling.strategy: parallel, coupling.predictor: none}}
      - {label: parallel + P2, set: {coupling.strategy: parallel, coupling.predictor: second_order}}
      - {label: sub-cycled 4, set: {coupling.strategy: subcycled, coupling.fluid_substeps: 4,
                                    coupling.predictor: none}}
      - {label: sub-cycled 4 + P2, set: {coupling.strategy: subcycled, coupling.fluid_substeps: 4,
                                         coupling.predictor: second_order}}
      - {label: implicit, set: {coupling.strategy: implicit, coupling.predictor: none}}
      - {label: implicit + P2, set: {coupling.strategy: implicit, coupling.predictor: second_order}}
  - key: coupling.step
    values: [1.2e-4, 6.0e-5, 3.0e-5, 1.5e-5, 7.5e-6]
repeats: 1
reference:
  run:
    name: implicit H = 4.6875e-7
    set: {coupling.strategy: implicit, coupling.predictor: second_order, coupling.step: 4.6875e-7}
analysis:
  refine: coupling.step
  errors: [piston_max, piston_l2, interface_energy]
