"""The planar solver as a component: configuration errors, effects as components, state,
failure messages."""

import json

import numpy as np
import pytest

from fluid import ConfigError, SimulationError, WallPath
from fluid.planar import PLANAR_EFFECTS, GasBlock, PlanarConfig, PlanarSolver, PlanarWall
from fluid.planar.problems import closed_box, end_walls, sod_channel


def small_channel(**overrides):
    return sod_channel(40, height_cells=16, **overrides)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"spacing": 0.0}, "spacing = 0.0: allowed is a number > 0"),
        ({"gamma": 1.0}, "gamma = 1.0: allowed is a number > 1"),
        ({"kernel": "cubic"}, "kernel = 'cubic': allowed are"),
        ({"periodic": {"z": (0.0, 1.0)}}, "periodic key 'z': allowed are"),
        (
            {"blocks": (GasBlock(0.0, 1.0, 0.0, 0.1, 1.0, 1.0),), "periodic": {"y": (0.0, 0.1)}},
            "periodic.y period 0.1: allowed is more than twice the kernel support",
        ),
        ({"effects": {"gravity": {}}}, "effects key = 'gravity': allowed are"),
        ({"effects": {"artificial_viscosity": {"a": -1.0}}}, "effects.artificial_viscosity.a = -1.0"),
        ({"walls": (PlanarWall("left", (0.1, 0.0), (1.0, 0.0)),)}, "on the gas side of wall 'left'"),
        ({"blocks": (GasBlock(0.0, 0.37, 0.0, 0.4, 1.0, 1.0),)}, "whole number of spacings"),
    ],
)
def test_bad_configurations_are_refused_naming_key_value_and_what_is_allowed(change, message):
    base = {
        "blocks": (GasBlock(0.0, 1.0, 0.0, 0.4, 1.0, 1.0),),
        "spacing": 0.025,
        "walls": end_walls(0.0, 1.0),
        "periodic": {"y": (0.0, 0.4)},
    }
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(".", r"\.")):
        PlanarConfig(**{**base, **change})


def test_configuration_round_trips_through_plain_data():
    config = small_channel(effects={"artificial_viscosity": {"b": 2.0}, "heat_conduction": {"alpha": 2.0}})
    data = json.loads(json.dumps(config.to_mapping()))
    assert PlanarConfig.from_mapping(data) == config
    with pytest.raises(ConfigError, match="planar fluid configuration key 'regions'"):
        PlanarConfig.from_mapping({**data, "regions": []})
    with pytest.raises(ConfigError, match="walls entry key 'speed'"):
        PlanarConfig.from_mapping({**data, "walls": [{"name": "w", "point": [0, 0], "normal": [1, 0], "speed": 1}]})


@pytest.mark.parametrize("name", sorted(PLANAR_EFFECTS))
def test_an_effect_left_out_is_never_evaluated(name):
    walls = {"mirror_particles": {}, "wall_repulsion": {}}
    effects = {
        "artificial_viscosity": {},
        **walls,
        "variable_smoothing_length": {},
        "heat_conduction": {},
        "body_force": {"gx": 0.0, "gy": -1.0},
    }
    solver = PlanarSolver(closed_box(12, effects={k: v for k, v in effects.items() if k != name}))
    solver.advance(0.02)
    d = solver.diagnostics()
    evaluations = d["evaluations"]
    assert name not in evaluations
    assert evaluations["pressure"] == 2 * d["steps"] > 0  # two stages a step (SSP-RK2)
    for other in set(effects) - {name}:
        assert evaluations[other] > 0


def test_heat_conduction_changes_a_shock_and_conserves_the_energy():
    runs = {}
    for conduct in (False, True):
        effects = {"artificial_viscosity": {}, "mirror_particles": {}, "variable_smoothing_length": {}}
        if conduct:
            effects["heat_conduction"] = {"alpha": 1.0, "alpha_pressure": 1.0}
        solver = PlanarSolver(small_channel(effects=effects))
        start = solver.diagnostics()["total_energy"]
        solver.advance(0.1)
        runs[conduct] = solver.fields()["e"]
        assert abs(solver.diagnostics()["total_energy"] / start - 1.0) < 1e-5
    assert np.abs(runs[True] - runs[False]).max() > 1e-3 * runs[False].max()


def test_gas_under_gravity_in_a_box_conserves_its_total_energy_with_the_potential():
    solver = PlanarSolver(
        closed_box(
            16,
            effects={
                "artificial_viscosity": {},
                "mirror_particles": {},
                "variable_smoothing_length": {},
                "body_force": {"gx": 0.0, "gy": -2.0},
            },
        )
    )
    start = solver.diagnostics()
    solver.advance(0.3)
    end = solver.diagnostics()
    assert end["kinetic"] > 1e-4 * start["internal"]  # the gas settles: it moves
    before = start["total_energy"] + start["potential_energy"]
    after = end["total_energy"] + end["potential_energy"]
    assert abs(after / before - 1.0) < 1e-5
    assert end["particles_outside"] == 0


def test_restored_state_repeats_bit_for_bit_and_a_moving_wall_needs_its_path():
    config = PlanarConfig(
        blocks=(GasBlock(0.0, 1.0, 0.0, 0.4, 1.0, 1.0),),
        spacing=0.025,
        walls=end_walls(0.0, 1.0, moving_left=True),
        periodic={"y": (0.0, 0.4)},
    )
    solver = PlanarSolver(config)
    path = WallPath.linear(0.0, 0.2, 0.0, 0.05, 0.25, 0.25)
    solver.advance(0.1, walls={"left": path})
    state = solver.save_state()
    solver.advance(0.2, walls={"left": path})
    first = solver.fields()
    load = solver.wall_load("left")
    solver.restore_state(state)
    assert solver.wall_position("left")[0] == pytest.approx(0.025)
    solver.advance(0.2, walls={"left": path})
    again = solver.fields()
    for key in first:
        assert np.array_equal(first[key], again[key]), key
    assert solver.wall_load("left") == load
    with pytest.raises(ConfigError, match=r"walls\['left'\] = None: the wall is 'moving'"):
        solver.advance(0.3)
    with pytest.raises(ConfigError, match="walls key 'right': allowed are the moving walls"):
        solver.advance(0.3, walls={"left": WallPath.at_rest(0.2, 0.3, 0.05), "right": WallPath.at_rest(0.2, 0.3, 0.0)})


def test_a_wall_driven_through_the_gas_stops_the_run_naming_the_particle_and_cause():
    config = PlanarConfig(
        blocks=(GasBlock(0.0, 0.5, 0.0, 0.4, 1.0, 1.0),),
        spacing=0.025,
        walls=end_walls(0.0, 0.5, moving_left=True),
        periodic={"y": (0.0, 0.4)},
        effects={"variable_smoothing_length": {}},
    )
    solver = PlanarSolver(config)  # no mirror ghosts, no repulsion: nothing holds the gas back
    path = WallPath.linear(0.0, 0.01, 0.0, 0.2, 20.0, 20.0)
    with pytest.raises(
        SimulationError,
        match=r"time step collapse: .* by the wall's approach .* "
        r"particle 0 \(x = .* pressed against wall 'left'",
    ):
        solver.advance(0.01, walls={"left": path})


def test_repulsion_alone_keeps_a_gas_thrown_at_a_wall_inside():
    """No mirror ghosts: the wall's repulsive force (27) alone stops a gas moving at it."""
    config = PlanarConfig(
        blocks=(GasBlock(0.0, 0.5, 0.0, 0.4, 1.0, 1.0, u=-0.5),),
        spacing=0.025,
        walls=end_walls(0.0, 0.5),
        periodic={"y": (0.0, 0.4)},
        effects={"artificial_viscosity": {}, "variable_smoothing_length": {}, "wall_repulsion": {}},
    )
    solver = PlanarSolver(config)
    solver.advance(0.3)
    d = solver.diagnostics()
    assert d["particles_outside"] == 0 and d["max_penetration"] == 0.0
    assert d["wall_impulse_x_left"] > 0.0  # the wall pushed the gas back (+x)
    assert d["momentum_x"] > -0.5 * d["mass"] * 0.5  # the gas has been slowed down


def test_both_integrators_solve_sod_alike():
    from fluid.planar.problems import SOD_TIME
    from fluid.riemann import solve_riemann
    from fluid.verification import l1_error

    exact = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)
    errors = []
    for integrator in ("ssp_rk2", "ssp_rk3"):
        solver = PlanarSolver(small_channel(integrator=integrator))
        solver.advance(SOD_TIME)
        f = solver.fields()
        errors.append(l1_error(f["rho"], exact.sample(f["x"], SOD_TIME).rho))
    assert errors[0] < 0.02  # 40 particles per unit length: measured 1.69e-2
    assert errors[1] == pytest.approx(errors[0], rel=0.05)


def test_hexagonal_lattice_has_six_equal_neighbours_and_the_square_lattices_density():
    from fluid.planar.initial import hexagonal_positions

    dx = 0.1
    x, y = hexagonal_positions(-1.0, 1.0, -1.0, 1.0, dx, origin=(0.03, -0.02))
    assert x.size == pytest.approx(4.0 / dx**2, rel=0.03)  # the particles per unit area of the square lattice
    assert np.any((x == 0.03) & (y == -0.02))
    inner = np.flatnonzero((np.abs(x) < 0.5) & (np.abs(y) < 0.5))
    distances = np.hypot(x[inner, None] - x[None, :], y[inner, None] - y[None, :])
    distances[distances == 0.0] = np.inf
    nearest = np.sort(distances, axis=1)[:, :7]
    a = dx * np.sqrt(2.0 / np.sqrt(3.0))
    assert nearest[:, :6] == pytest.approx(a, rel=1e-12)
    assert np.all(nearest[:, 6] > 1.7 * a)  # the next ones sqrt(3) a away


def test_sedov_refuses_an_unknown_lattice_centre_or_deposit():
    from fluid.planar.problems import sedov

    for kwargs, name in (
        ({"arrangement": "random"}, "arrangement"),
        ({"centre": "edge"}, "centre"),
        ({"blast_h": 0.001}, "blast_h"),
    ):
        with pytest.raises(ConfigError, match=name):
            sedov(52, **kwargs)
