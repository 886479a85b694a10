# The seed case (seed_piston.yaml) with an obstacle in its channel: a scene 1D cannot describe.
# The shock of the membrane at 0.5 m passes a fixed block (10 cm long, 12 cm high: a quarter of the
# channel) before it reaches the elastically supported piston at x = 0: part of it reflects
# from the block's face, the rest diffracts round its corners, and the piston takes the pressure
# integrated over its face; the shock the piston reflects meets the block again on its way back.
# The channel is periodic across (a row of blocks, one every 48 cm), its height fixed whatever the
# resolution; the piston area is that of the seed case, its face times a depth. Measured against
# runs of ours at finer spacings in docs/measurements/planar.md ("A shock passing an obstacle").
name: shock_obstacle_2d
description: the seed case with a fixed block in its 2D channel (planar SPH, periodic across)
end_time: 0.006         # the piston's first swing out (its largest excursion is at ~6.7 ms)
fluid:
  tube: {x_left: 0.0, x_right: 1.0}
  left: piston
  right: fixed
  regions:
    - {x_start: 0.0, x_end: 0.5, rho: 1.0, u: 0.0, p: 1.0e5}     # next to the piston
    - {x_start: 0.5, x_end: 1.0, rho: 10.0, u: 0.0, p: 1.0e6}    # beyond the membrane
  dimension: 2
  n_particles: 50        # along the tube: spacing 20 mm (1170 particles: 24 rows less the block)
  channel_height: 0.48   # m, periodic across: at 20 mm twice the kernel support of gas expanded to 3 h0
  obstacles:
    - {x_start: 0.2, x_end: 0.3, y_start: 0.18, y_end: 0.3}
  # the repulsive force (27) of the block's faces within 0.1 spacing: it keeps the gas that flows
  # along them and round the corners out of the block (the mirrors' push vanishes at a face), and
  # leaves alone the gas the shock's reflection squeezes against the block's face (3.8 times: 0.13
  # spacing); the piston keeps its mirrors only (its load is all their push)
  obstacle_repulsion: {r0_factor: 0.1}
  gamma: 1.4
  # h = 1.3 spacings (the fluid's default), not seed_piston_2d.yaml's 1.5: at 1.5 the 5 mm run
  # stopped at 5.7 ms with a particle pressed against the retreating piston (its mirrors' push
  # vanishes at the wall); the runs compared against each other all carry the stretched lattice's
  # bias (docs/measurements/planar.md)
  effects:
    artificial_viscosity: {a: 1.0, b: 1.0}   # Monaghan's, eqs. (17)-(19): the shocks need it
    mirror_particles: {}                      # type-2 wall particles: the piston, the end, the block
    variable_smoothing_length: {}             # h from the density, eq. (24)
piston:
  area: 0.01             # m^2, as in the seed case
  ambient_pressure: 1.0e5
structure:
  fmu: builtin
  parameters: {mass: 0.5, alpha: -0.05}
  effects:
    spring: {stiffness: 1.0e5}
    damping: {coefficient: 0.01}
coupling:
  mode: two_way
  strategy: serial_staggered
  step: 1.0e-5
  predictor: second_order
output:
  snapshot_times: [0.4e-3, 0.9e-3, 2.0e-3]
