# Study 2: SPH resolution on the seed tube against the exact Riemann solution at the
# paper's 0.743 ms (the shock is ~5 cm from the piston, which has not moved yet: the gas is still
# the exact solution of its Riemann problem). Two SPH variants: the fluid package's defaults
# (Gaussian kernel, summation density (10), variable h (24)) and the paper's choices (the quartic
# kernel (12) with the normalised density (14)).
#   cosim study studies/sph_resolution.yaml
name: sph_resolution
description: SPH resolution, 500 ... 8000 particles, against the exact solution at 0.743 ms
scenario: ../scenarios/seed_piston.yaml
set: {end_time: 0.75e-3}                      # 75 coupling steps; the snapshot stays at 0.743 ms
axes:
  - name: sph
    cases:
      - {label: "defaults: Gaussian, summation (10)", set: {}}
      - {label: "paper: quartic (12), normalised (14)", set: {fluid.kernel: quartic, fluid.density: normalised}}
  - key: fluid.n_particles
    values: [500, 1000, 2000, 4000, 8000]
repeats: 3
reference: {exact: true}
analysis:
  refine: fluid.n_particles
  resolution: count                            # h = 1 / N
  errors: [rho_l1, u_l1, p_l1]
