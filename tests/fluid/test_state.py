"""save_state / restore_state make the next advance bit-identical (rollback)."""

import numpy as np
import pytest
from fluid_test_support import fig7_config

from fluid import WALL_PRESSURES, FluidConfig, GasRegion, SPHSolver, WallPath


@pytest.mark.parametrize("density", ["summation", "continuity"])
def test_restore_repeats_an_advance_bit_for_bit(density):
    config = fig7_config(
        300,
        left_wall="moving",
        density=density,
        effects={
            "artificial_viscosity": {},
            "mirror_particles": {},
            "variable_smoothing_length": {},
            "wall_repulsion": {},
            "physical_viscosity": {"mu": 1e-3},
        },
    )
    solver = SPHSolver(config)
    solver.advance(1e-4, left=WallPath.linear(0.0, 1e-4, 0.0, 1e-3, 0.0, 20.0))
    state = solver.save_state()
    path = WallPath.hermite(1e-4, 3e-4, 1e-3, 5e-3, 20.0, 15.0)
    solver.advance(3e-4, left=path)
    first = (solver.fields(), solver.diagnostics(), solver.wall_pressure("left"))
    solver.advance(4e-4, left=WallPath.at_rest(3e-4, 4e-4, 5e-3))  # go on, then roll back
    solver.restore_state(state)
    assert solver.t == 1e-4
    solver.advance(3e-4, left=path)
    second = (solver.fields(), solver.diagnostics(), solver.wall_pressure("left"))
    for key in first[0]:
        assert np.array_equal(first[0][key], second[0][key]), key
    for key, value in first[1].items():
        if key != "seconds":
            assert value == second[1][key], key
    assert first[2] == second[2]


def test_saved_state_is_a_copy():
    solver = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=50))
    state = solver.save_state()
    x = state["arrays"]["x"].copy()
    solver._ws.x[:10] += 1.0  # mutate the live arrays
    assert np.array_equal(state["arrays"]["x"], x)


def test_restore_rejects_a_state_of_another_solver():
    a = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=50))
    b = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=60))
    with pytest.raises(ValueError, match="shape"):
        a.restore_state(b.save_state())


@pytest.mark.parametrize("estimate", sorted(WALL_PRESSURES))
def test_wall_pressure_right_after_a_restore_is_the_saved_one(estimate):
    solver = SPHSolver(fig7_config(200, left_wall="moving", wall_pressure=estimate))
    solver.advance(1e-4, left=WallPath.linear(0.0, 1e-4, 0.0, 2e-3, 0.0, 40.0))
    state, saved = solver.save_state(), solver.wall_pressure("left")
    solver.advance(2e-4, left=WallPath.linear(1e-4, 2e-4, 2e-3, 5e-3, 40.0, 20.0))
    assert solver.wall_pressure("left") != saved
    solver.restore_state(state)
    assert solver.wall_pressure("left") == saved
