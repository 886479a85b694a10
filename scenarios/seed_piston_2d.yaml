# The seed case (seed_piston.yaml) computed in the plane: the same tube as a straight channel
# periodic across, so the 2D gas follows the 1D scene's flow; the planar fluid FMU gives the
# piston the pressure integrated over its face. Its piston history matches the 1D run's within the
# resolution error (docs/measurements/planar.md, "The 2D seed scene"). The piston area is the same
# 0.01 m^2: the face (channel_rows spacings high) times a depth. 4800 particles.
name: seed_piston_2d
description: the seed case in a straight 2D channel (planar SPH, periodic across)
end_time: 0.03          # two spring-mass periods 2 pi sqrt(m/k) = 14 ms
fluid:
  tube: {x_left: 0.0, x_right: 1.0}
  left: piston
  right: fixed
  regions:
    - {x_start: 0.0, x_end: 0.5, rho: 1.0, u: 0.0, p: 1.0e5}     # next to the piston
    - {x_start: 0.5, x_end: 1.0, rho: 10.0, u: 0.0, p: 1.0e6}    # beyond the membrane
  dimension: 2           # fluid.planar in a straight channel
  n_particles: 200       # along the tube: spacing 5 mm
  channel_rows: 24       # across the channel (periodic): 12 cm; h grows to 2.1 h0 in the expanded gas
  gamma: 1.4
  # h = 1.5 spacings, not the 1D scene's 1.3: the gas this scene squeezes or stretches along x only
  # (the dense gas expands 2.6 times, h/dx along x falls to 0.81 at 1.3) would carry 4 % less
  # pressure across the channel than its own (docs/measurements/planar.md, "The 2D seed scene")
  h_factor: 1.5
  # kernel and density: the fluid package's measured defaults (Gaussian kernel, summation
  # density); see docs/measurements/fluid.md. Only the effects named here are computed.
  effects:
    artificial_viscosity: {a: 1.0, b: 1.0}   # Monaghan's, eqs. (17)-(19): the shocks need it
    mirror_particles: {}                      # type-2 wall particles: the walls
    variable_smoothing_length: {}             # h from the density, eq. (24): the rarefaction needs it
piston:
  area: 0.01             # m^2, see above
  ambient_pressure: 1.0e5  # Pa behind the piston: the gas next to it starts in equilibrium
structure:
  fmu: builtin           # the project's HHT-alpha FMU
  parameters: {mass: 0.5, alpha: -0.05}
  effects:               # the terms of eq. (28) besides the inertia; one not named is zero
    spring: {stiffness: 1.0e5}     # N/m, linear (stiffness_cubic: 0)
    damping: {coefficient: 0.01}   # kg/s
coupling:
  mode: two_way          # the gas pushes the piston, the piston moves the gas's wall
  strategy: serial_staggered
  step: 1.0e-5
  predictor: second_order
