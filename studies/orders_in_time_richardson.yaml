# Study 3b: the same runs as orders_in_time.yaml (all of them come from the run cache),
# measured against each scheme's own Richardson extrapolation instead of the fine implicit run:
# an error that does not change with H (the fluid's own CFL time stepping, the same in every run)
# cancels, so what is left is the coupling's convergence. The order of each extrapolation is
# estimated from the scheme's three finest steps.
#   cosim study studies/orders_in_time_richardson.yaml
name: orders_in_time_richardson
description: observed orders in H of each coupling strategy, against each scheme's Richardson limit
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
  richardson: {axis: coupling.step}
analysis:
  refine: coupling.step
  errors: [piston_max, piston_l2]
