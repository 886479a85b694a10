# Study 3: observed orders in time of every coupling strategy, with and without the
# structural predictors, on the seed case. The structure integrates with sub-steps of at most
# 1e-6 s (its own HHT error then does not scale with H), and the fluid takes its own CFL steps of
# ~7e-7 s inside every H: what is left to converge with H is the coupling.
#   cosim study studies/orders_in_time.yaml
name: orders_in_time
description: observed orders in H of each coupling strategy and predictor, seed case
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
    name: implicit H = 1.875e-6
    set: {coupling.strategy: implicit, coupling.predictor: second_order, coupling.step: 1.875e-6}
analysis:
  refine: coupling.step
  errors: [piston_max, piston_l2, interface_energy]
