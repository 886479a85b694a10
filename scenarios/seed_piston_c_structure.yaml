# The seed case (scenarios/seed_piston.yaml) with a structure FMU from another tool: the project's
# C structure FMU (fmus/, RK4, no state saving) stands in for a foreign export. Copy this file to
# swap in your own FMU: point structure.fmu at its file (a path, relative to this file, e.g.
# my_piston.fmu) and map the master's roles onto its variable and parameter names.
#
#   cosim run scenarios/seed_piston_c_structure.yaml
#   cosim inspect c_structure                # its variables, units and capability flags
name: seed_piston_c_structure
description: seed case with the C structure FMU swapped in through the role map
end_time: 0.03
fluid:
  tube: {x_left: 0.0, x_right: 1.0}
  left: piston
  right: fixed
  regions:
    - {x_start: 0.0, x_end: 0.5, rho: 1.0, u: 0.0, p: 1.0e5}
    - {x_start: 0.5, x_end: 1.0, rho: 10.0, u: 0.0, p: 1.0e6}
  n_particles: 500
  gamma: 1.4
  effects:
    artificial_viscosity: {a: 1.0, b: 1.0}
    mirror_particles: {}
    variable_smoothing_length: {}
piston:
  area: 0.01
  ambient_pressure: 1.0e5
structure:
  # 'c_structure' names the FMU the project builds (cosim build-fmus; built on first use into the
  # build folder); any other FMU is named by its file: fmu: path/to/model.fmu
  fmu: c_structure
  variables: {force: F, displacement: s, velocity: v, acceleration: a}   # role -> its variable
  # the structure effects below reach the FMU through these names (a role not mapped is not set);
  # 'mass' is read, not set: with it the master computes the structure's energies, which this FMU
  # does not report (m v^2/2, k s^2/2 + k3 s^4/4, the damper's c v^2), for the energy balance
  parameter_names: {stiffness: k, stiffness_cubic: k3, damping: d, mass: m}
  parameters: {m: 0.5, h_max: 1.0e-6}   # its other parameters, under its own names
  # held over a step (the FMI default), unlike the builtin FMU's linear load; the FMU declares
  # canInterpolateInputs, so 'linear' (its default when not given) has the master ramp the force
  # with fmi2SetRealInputDerivatives
  input_hold: constant
  effects:
    spring: {stiffness: 1.0e5}
    damping: {coefficient: 0.01}
coupling:
  mode: two_way
  # explicit strategies only: the FMU declares canGetAndSetFMUstate="false", so 'implicit' stops
  # before the run with a message naming it
  strategy: serial_staggered
  step: 1.0e-5
  predictor: second_order
output:
  snapshot_times: [0.743e-3]
