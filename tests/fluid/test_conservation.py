"""Conservation in a closed tube and a gas at rest that stays at rest."""

import numpy as np
import pytest
from fluid_test_support import SOD_TIME, assert_physical, sod_config

from fluid import FluidConfig, GasRegion, SPHSolver, WallPath


def test_closed_tube_conserves_mass_and_energy():
    solver = SPHSolver(sod_config(400))
    start = solver.diagnostics()
    # long enough for both waves to reflect from the walls several times
    solver.advance(4 * SOD_TIME)
    end = solver.diagnostics()
    assert_physical(solver)
    assert end["mass"] == start["mass"]
    assert abs(end["total_energy"] / start["total_energy"] - 1.0) < 1e-4
    # fixed walls do no work
    assert abs(end["wall_work_left"]) < 1e-12 and abs(end["wall_work_right"]) < 1e-12


@pytest.mark.parametrize("wall", ["fixed", "moving"])
def test_uniform_gas_at_rest_stays_at_rest(wall):
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, 1.2, 0.0, 1e5),),
        n_particles=200,
        left_wall=wall,
        effects={
            "artificial_viscosity": {},
            "mirror_particles": {},
            "variable_smoothing_length": {},
            "wall_repulsion": {},
        },
    )
    solver = SPHSolver(config)
    x0 = solver.fields()["x"]
    path = WallPath.at_rest(0.0, 2e-3, 0.0) if wall == "moving" else None
    solver.advance(2e-3, left=path)
    f = solver.fields()
    c = np.sqrt(1.4 * 1e5 / 1.2)
    assert np.max(np.abs(f["u"])) < 1e-9 * c
    assert np.max(np.abs(f["x"] - x0)) < 1e-12
    assert np.allclose(f["p"], f["p"][100], rtol=1e-9)  # next to the walls too
    assert_physical(solver)
