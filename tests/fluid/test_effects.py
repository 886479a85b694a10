"""Effects as components: parametrised over the registry; each term against what it must do."""

import numpy as np
import pytest
from fluid_test_support import assert_physical, sod_config

from fluid import EFFECTS, FluidConfig, GasRegion, SPHSolver

# physical_viscosity needs a viscosity that matters at this scale to be exercised
PARAMS = {"physical_viscosity": {"mu": 1e-3}}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EFFECTS))
def test_effect_alone_on_top_of_the_core_keeps_sod_physical(name):
    effects = {"artificial_viscosity": {}, "mirror_particles": {}, name: PARAMS.get(name, {})}
    solver = SPHSolver(sod_config(200, effects=effects))
    solver.advance(0.05)
    assert_physical(solver)
    counts = solver.diagnostics()["evaluations"]
    # once per right-hand side; smoothing and ghost effects also when the particle set is
    # refreshed for output, like the neighbour search
    reference = "pressure" if EFFECTS[name].PHASE == "rates" else "neighbour_search"
    assert counts[name] == counts[reference]


@pytest.mark.parametrize("name", sorted(EFFECTS))
def test_a_switched_off_effect_is_never_evaluated(name):
    effects = {other: PARAMS.get(other, {}) for other in EFFECTS if other != name}
    solver = SPHSolver(sod_config(200, effects=effects))
    solver.advance(0.02)
    counts = solver.diagnostics()["evaluations"]
    assert name not in counts
    assert all(counts[other] > 0 for other in effects)


def test_physical_viscosity_matches_the_viscous_term_of_navier_stokes():
    # u = A sin(kx) in a uniform gas: (15)-(16) give du/dt = (4/3)(mu/rho) d2u/dx2.
    mu, rho, amplitude = 2e-3, 1.0, 1e-3
    k = 2 * np.pi
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, rho, 0.0, 1.0),),
        n_particles=400,
        effects={"physical_viscosity": {"mu": mu}, "mirror_particles": {}},
    )
    solver = SPHSolver(config)
    ws = solver._ws
    n = ws.n_real
    ws.v[:n] = amplitude * np.sin(k * ws.x[:n])
    solver._particle_set()
    solver._rates()
    pressure_only = SPHSolver(FluidConfig(regions=config.regions, n_particles=400, effects={"mirror_particles": {}}))
    pressure_only._ws.v[:n] = ws.v[:n]
    pressure_only._particle_set()
    pressure_only._rates()
    viscous = ws.acc[:n] - pressure_only._ws.acc[:n]
    exact = -(4.0 / 3.0) * mu / rho * k * k * ws.v[:n]
    inner = slice(20, n - 20)
    assert np.max(np.abs(viscous[inner] - exact[inner])) < 0.02 * np.max(np.abs(exact))
    # heating (4/3) mu (du/dx)^2 / rho, as (22) gives for uniaxial flow
    heating = ws.dedt[:n] - pressure_only._ws.dedt[:n]
    dudx = amplitude * k * np.cos(k * ws.x[:n])
    expected = (4.0 / 3.0) * mu * dudx**2 / rho
    assert np.max(np.abs(heating[inner] - expected[inner])) < 0.02 * np.max(expected)


def test_wall_repulsion_is_equation_27_divided_by_r_squared():
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),),
        n_particles=100,
        effects={"wall_repulsion": {"strength_factor": 2.0}},
    )
    solver = SPHSolver(config)
    ws = solver._ws
    n = ws.n_real
    r0 = 0.5 * 0.01  # half the initial spacing
    strength = 2.0 * 1.4  # strength_factor * c0^2
    ws.x[0] = 0.6 * r0  # push the first particle towards the left wall
    solver._particle_set()
    solver._rates()
    pressure_only = SPHSolver(FluidConfig(regions=config.regions, n_particles=100, effects={}))
    pressure_only._ws.x[:n] = ws.x[:n]
    pressure_only._particle_set()
    pressure_only._rates()
    r = 0.6 * r0
    expected = strength * ((r0 / r) ** 12 - (r0 / r) ** 4) * r / r**2
    assert ws.acc[0] - pressure_only._ws.acc[0] == pytest.approx(expected, rel=1e-10)
    assert ws.wall_force[0] == pytest.approx(ws.m[0] * expected, rel=1e-10)
