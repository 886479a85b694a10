# The seed paper's case (Frunzulica, Dumitrache & Stoia-Djeska 2010, section 5, Figs. 5-7):
# a shock tube closed at x = 0 by an elastically supported piston and at x = 1 m by a fixed wall.
# The paper gives neither the tube length, nor the piston area, nor gamma; our choices:
#   - tube length 1 m, membrane at 0.5 m: the shock (~601 m/s) reaches the piston at ~0.83 ms, so
#     at the paper's 0.743 ms it is ~5 cm from the piston, moving towards it, as its Fig. 7 shows;
#   - gamma = 1.4 (air);
#   - piston area 0.01 m^2 (a bore of 11.3 cm): the pressure rise behind the shock (~1.85e5 Pa)
#     then loads the spring with ~1.9 kN, a static deflection of ~2 cm for k = 1e5 N/m: a few
#     particle spacings of the low-density gas (measured: the reflected shock loads it harder, the
#     piston swings to 0.11 m), enough for the wall motion to act back on the
#     gas, while staying far from the other end.
name: seed_piston
description: shock tube closed by an elastically supported piston (seed paper, Figs. 6-7)
end_time: 0.03          # two spring-mass periods 2 pi sqrt(m/k) = 14 ms
fluid:
  tube: {x_left: 0.0, x_right: 1.0}
  left: piston
  right: fixed
  regions:
    - {x_start: 0.0, x_end: 0.5, rho: 1.0, u: 0.0, p: 1.0e5}     # next to the piston
    - {x_start: 0.5, x_end: 1.0, rho: 10.0, u: 0.0, p: 1.0e6}    # beyond the membrane
  n_particles: 500
  gamma: 1.4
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
output:
  snapshot_times: [0.743e-3]
