# What a tolerance costs on the strong shock (scenarios/hard/strong_shock.yaml: a pressure ratio
# of 1e4, the shock reaching the piston at 0.67 ms): adaptive coupling steps over their tolerance
# beside fixed steps H, the scene's implicit coupling, 1.2 ms, against a finer implicit run. One
# run at a time, the adaptive runs within the fixed runs' range of steps, CPU time as the cost
# (the machine is shared):
#   cosim study studies/tolerance/strong_shock.yaml    (~3 min on 2 shared cores)
name: tolerance_strong_shock
description: strong shock, implicit coupling, 1.2 ms - adaptive coupling step over its tolerance beside fixed H
scenario: ../../scenarios/hard/strong_shock.yaml
set: {output.snapshot_times: []}
axes:
  - name: stepping
    series:
      - {label: fixed H, key: coupling.step, values: [4.0e-5, 2.0e-5, 1.0e-5, 5.0e-6, 2.5e-6, 1.25e-6]}
      - label: adaptive
        set: {coupling.step: 1.0e-5, coupling.step_control: {min_step: 1.0e-8, max_step: 4.0e-5}}
        key: coupling.step_control.tolerance
        values: [1.0e-1, 1.0e-2, 1.0e-3, 1.0e-4]
        # the floor for the piston at rest before the shock: the tolerance times 5 mm (its swing)
        zip: {coupling.step_control.absolute: [5.0e-4, 5.0e-5, 5.0e-6, 5.0e-7]}
repeats: 3
reference:
  run: {name: implicit H = 6.25e-7, set: {coupling.step: 6.25e-7}}
analysis: {refine: stepping, errors: [piston_max], cost: cpu_time_s}
