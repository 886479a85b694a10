# What a tolerance costs on the seed case: adaptive coupling steps (coupling.step_control over its
# tolerance) beside fixed steps H, serial staggered with the 2nd-order predictor (the seed file's
# strategy), 10 ms (the shock's arrival at 0.83 ms, its reflections, most of a spring period),
# against a finer implicit run; the adaptive runs within the fixed runs' range of steps. One
# run at a time, CPU time as the cost (the machine is shared):
#   cosim study studies/tolerance/seed.yaml            (~3 min on 2 shared cores)
name: tolerance_seed
description: seed case, CSS + 2nd-order predictor, 10 ms - adaptive coupling step over its tolerance beside fixed H
scenario: ../../scenarios/seed_piston.yaml
set: {end_time: 0.01, output.snapshot_times: []}
axes:
  - name: stepping
    series:
      - {label: fixed H, key: coupling.step, values: [1.0e-3, 5.0e-4, 2.0e-4, 1.0e-4, 5.0e-5, 2.5e-5, 1.0e-5]}
      - label: adaptive
        set: {coupling.step: 1.0e-5, coupling.step_control: {min_step: 1.0e-8, max_step: 1.0e-3}}
        key: coupling.step_control.tolerance
        values: [1.0e-1, 1.0e-2, 1.0e-3, 1.0e-4]
        # the floor for the piston at rest before the shock: the tolerance times 1 cm
        zip: {coupling.step_control.absolute: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6]}
      - label: adaptive (energy)
        set: {coupling.step: 1.0e-5, coupling.step_control: {min_step: 1.0e-8, max_step: 1.0e-3}}
        key: coupling.step_control.energy_tolerance
        values: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6]
        # the floor before the gas has done work: the tolerance times 100 J
        zip: {coupling.step_control.energy_absolute: [1.0e-1, 1.0e-2, 1.0e-3, 1.0e-4]}
repeats: 3
reference:
  run: {name: implicit H = 1.25e-6, set: {coupling.strategy: implicit, coupling.step: 1.25e-6}}
analysis: {refine: stepping, errors: [piston_max, interface_energy], cost: cpu_time_s}
