# What a tolerance costs on the light piston at rho c A H / m = 10 (scenarios/hard/light_piston.yaml,
# m = 3.74e-6 kg, implicit coupling; studies/stability/ sweeps the ratio): adaptive coupling steps
# over their tolerance beside fixed steps H, 2 ms, against a finer implicit run. The implicit
# iterations do not converge at H = 2e-5 s (ratio 20): no step above 1e-5 s. The fluid steps at
# Courant 0.1 (at most 1.7 us, inside every coupling step): at the scene's Courant 1.0 its own
# step is the coupling step and its time integration error, 4e-4 m at H = 5 us, hides the
# coupling's. The piston starts impulsively (a 50 N step load): the adaptive runs start at
# 0.1 us. One run at a time, CPU time as the cost (the machine is shared):
#   cosim study studies/tolerance/light_piston.yaml    (~6 min on 2 shared cores)
name: tolerance_light_piston
description: light piston (rho c A H / m = 10 at H = 1e-5 s), implicit coupling, 2 ms - adaptive coupling step over its tolerance beside fixed H
scenario: ../../scenarios/hard/light_piston.yaml
set: {output.snapshot_times: [], fluid.courant: 0.1}
axes:
  - name: stepping
    series:
      - {label: fixed H, key: coupling.step, values: [1.0e-5, 5.0e-6, 2.5e-6, 1.25e-6]}
      - label: adaptive
        set: {coupling.step: 1.0e-7, coupling.step_control: {min_step: 1.0e-8, max_step: 1.0e-5}}
        key: coupling.step_control.tolerance
        values: [1.0e-1, 1.0e-2, 1.0e-3, 1.0e-4]
        # the floor for the piston starting at rest: the tolerance times 2 cm (its travel)
        zip: {coupling.step_control.absolute: [2.0e-3, 2.0e-4, 2.0e-5, 2.0e-6]}
repeats: 3
reference:
  run: {name: implicit H = 3.125e-7, set: {coupling.step: 3.125e-7}}
analysis: {refine: stepping, errors: [piston_max], cost: cpu_time_s}
