"""Walls of the planar solver: a gas at rest in closed boxes (axis-aligned and inclined), a
piston driving the exact shock, and the force on a moving wall integrated over its length."""

import math

import numpy as np
import pytest

from fluid import FluidConfig, GasRegion, SPHSolver, WallPath
from fluid.planar import GasBlock, PlanarConfig, PlanarSolver, PlanarWall
from fluid.planar.initial import lattice
from fluid.planar.problems import closed_box, end_walls
from fluid.riemann import GasState, piston_shock, reflected_shock, solve_riemann
from fluid.verification import front_position, plateau_value

GAS = GasState(1.0, 0.0, 1.0)
PISTON_SPEED = 0.5


def rotated(vectors, angle):
    c, s = math.cos(angle), math.sin(angle)
    return [(c * x - s * y, s * x + c * y) for x, y in vectors]


def rotated_channel(length, width, spacing, angle, moving_piston=False):
    """A channel [0, length] x [0, width] closed by four walls, turned by ``angle`` about the
    origin, and its lattice turned alike (the configuration has no blocks)."""
    corners = {
        "piston": ((0.0, 0.0), (1.0, 0.0)),
        "end": ((length, 0.0), (-1.0, 0.0)),
        "bottom": ((0.0, 0.0), (0.0, 1.0)),
        "top": ((0.0, width), (0.0, -1.0)),
    }
    walls = tuple(
        PlanarWall(name, *rotated([point, normal], angle), "moving" if name == "piston" and moving_piston else "fixed")
        for name, (point, normal) in corners.items()
    )
    particles = lattice((GasBlock(0.0, length, 0.0, width, GAS.rho, GAS.p),), spacing, 1.4)
    turned = np.array(rotated(zip(particles["x"], particles["y"]), angle))
    particles["x"], particles["y"] = turned[:, 0].copy(), turned[:, 1].copy()
    return PlanarConfig(blocks=(), spacing=spacing, walls=walls), particles


@pytest.mark.parametrize("angle", [0.0, math.radians(30.0)])
def test_gas_at_rest_in_a_closed_box_stays_at_rest(angle):
    config, particles = rotated_channel(0.5, 0.25, 1 / 40, angle)
    solver = PlanarSolver(config, particles)
    start = solver.diagnostics()
    assert start["n_ghosts"] > 0
    pressure = float(np.mean(solver.fields()["p"]))  # the lattice's summation density sets it
    for name in ("piston", "end", "bottom", "top"):
        assert solver.wall_pressure(name) == pytest.approx(pressure, rel=1e-9)
    solver.advance(0.2)
    end, f = solver.diagnostics(), solver.fields()
    assert end["mass"] == start["mass"]
    assert abs(end["total_energy"] / start["total_energy"] - 1.0) < 1e-12
    assert np.abs(np.hypot(f["u"], f["v"])).max() < 1e-10
    assert end["particles_outside"] == 0


@pytest.mark.parametrize("estimate", ["ghost_pressure", "ghost_mean_pressure"])
def test_box_wall_loads_add_up_to_pressure_times_perimeter(estimate):
    solver = PlanarSolver(closed_box(20, p=2.0, wall_pressure=estimate))
    f = solver.fields()
    pressure = float(np.mean(f["p"]))
    loads = [solver.wall_load(name) for name in ("left", "right", "bottom", "top")]
    assert loads == pytest.approx([pressure] * 4, rel=1e-9)  # face length 1 m each
    assert solver.face_lengths.tolist() == pytest.approx([1.0] * 4)


def piston_channel(cells=200, height_cells=10, t_end=0.3):
    dx = 1.0 / cells
    height = height_cells * dx
    config = PlanarConfig(
        blocks=(GasBlock(0.0, 1.0, 0.0, height, GAS.rho, GAS.p),),
        spacing=dx,
        walls=end_walls(0.0, 1.0, moving_left=True),
        periodic={"y": (0.0, height)},
    )
    solver = PlanarSolver(config)
    path = WallPath.linear(0.0, t_end, 0.0, PISTON_SPEED * t_end, PISTON_SPEED, PISTON_SPEED)
    solver.advance(t_end, walls={"left": path})
    return solver, height


@pytest.mark.slow
def test_piston_drives_the_exact_shock_and_its_load_is_the_pressure_over_its_length():
    t_end = 0.3
    solver, height = piston_channel(t_end=t_end)
    exact = piston_shock(GAS, PISTON_SPEED, gamma=1.4, gas_side="right")
    f = solver.fields()
    assert solver.wall_position("left") == pytest.approx((PISTON_SPEED * t_end, PISTON_SPEED))
    shock = front_position(f["x"], f["rho"], 0.5 * (GAS.rho + exact.behind.rho), "right_to_left")
    assert shock == pytest.approx(exact.speed * t_end, abs=3 / 200)
    middle = (PISTON_SPEED * t_end + 0.04, shock - 0.04)
    assert plateau_value(f["x"], f["p"], *middle) == pytest.approx(exact.behind.p, rel=0.01)
    assert plateau_value(f["x"], f["u"], *middle) == pytest.approx(PISTON_SPEED, rel=0.01)
    assert np.abs(f["v"]).max() < 1e-9  # periodic across: the flow stays one-dimensional
    # the pressure integrated over the piston's face (per unit depth) and its mean
    assert solver.wall_load("left") == pytest.approx(exact.behind.p * height, rel=2e-3)
    assert solver.wall_pressure("left") == pytest.approx(exact.behind.p, rel=2e-3)


@pytest.mark.slow
def test_moving_wall_work_and_impulse_are_the_exact_ones_and_close_the_energy_balance():
    t_end = 0.3
    solver, height = piston_channel(t_end=t_end)
    d = solver.diagnostics()
    gained = d["total_energy"] - GAS.p / 0.4 * 1.0 * height  # from the gas at rest, per depth
    exact = piston_shock(GAS, PISTON_SPEED, gamma=1.4, gas_side="right")
    assert d["wall_work_left"] == pytest.approx(exact.behind.p * height * PISTON_SPEED * t_end, rel=2e-3)
    assert d["wall_impulse_x_left"] == pytest.approx(exact.behind.p * height * t_end, rel=2e-3)
    assert abs(d["wall_impulse_y_left"]) < 1e-9 * d["wall_impulse_x_left"]
    assert d["wall_load_work_left"] == pytest.approx(d["wall_work_left"], rel=0.01)
    assert d["wall_work_left"] == pytest.approx(gained, rel=1e-4)


def test_inclined_piston_in_a_closed_channel_drives_the_exact_shock():
    angle, t_end = math.radians(30.0), 0.2
    config, particles = rotated_channel(0.6, 0.1, 1 / 100, angle, moving_piston=True)
    solver = PlanarSolver(config, particles)
    path = WallPath.linear(0.0, t_end, 0.0, PISTON_SPEED * t_end, PISTON_SPEED, PISTON_SPEED)
    solver.advance(t_end, walls={"piston": path})
    exact = piston_shock(GAS, PISTON_SPEED, gamma=1.4, gas_side="right")
    f = solver.fields()
    along = f["x"] * math.cos(angle) + f["y"] * math.sin(angle)
    shock = front_position(along, f["rho"], 0.5 * (GAS.rho + exact.behind.rho), "right_to_left")
    assert shock == pytest.approx(exact.speed * t_end, abs=3 / 100)
    assert solver.face_lengths[0] == pytest.approx(0.1)
    assert solver.wall_pressure("piston") == pytest.approx(exact.behind.p, rel=5e-3)
    speed = f["u"] * math.cos(angle) + f["v"] * math.sin(angle)
    behind = (PISTON_SPEED * t_end + 0.03, shock - 0.03)
    assert plateau_value(along, speed, *behind) == pytest.approx(PISTON_SPEED, rel=0.02)
    assert solver.diagnostics()["particles_outside"] == 0


@pytest.mark.slow
def test_seed_channel_piston_load_follows_the_1d_solver_and_the_exact_reflection():
    """The seed case (§5) as a channel 16 spacings high, periodic across, the piston held: the
    shock reaches it at 0.83 ms and reflects; the planar piston pressure against the 1D solver at
    the same spacing and against the exact reflected pressure."""
    dx, height = 0.01, 0.16
    blocks = (GasBlock(0.0, 0.5, 0.0, height, 1.0, 1e5), GasBlock(0.5, 1.0, 0.0, height, 10.0, 1e6))
    planar = PlanarSolver(
        PlanarConfig(
            blocks=blocks, spacing=dx, periodic={"y": (0.0, height)}, walls=end_walls(0.0, 1.0, moving_left=True)
        )
    )
    line = SPHSolver(
        FluidConfig(
            regions=(GasRegion(0.0, 0.5, 1.0, 0.0, 1e5), GasRegion(0.5, 1.0, 10.0, 0.0, 1e6)),
            n_particles=100,
            spacing="equal_spacing",
            left_wall="moving",
        )
    )
    history = []
    for k in range(1, 121):
        t = k * 1e-5
        planar.advance(t, walls={"left": WallPath.at_rest(planar.t, t, 0.0)})
        line.advance(t, left=WallPath.at_rest(line.t, t, 0.0))
        history.append((planar.wall_pressure("left"), line.wall_pressure("left")))
    history = np.array(history)
    star = solve_riemann((1.0, 0.0, 1e5), (10.0, 0.0, 1e6), gamma=1.4)
    exact = reflected_shock(GasState(1.0, 0.0, 1e5), GasState(star.rho_star_left, star.u_star, star.p_star), gamma=1.4)
    assert history[-1, 0] == pytest.approx(exact.behind.p, rel=0.02)  # measured -1.5 %
    assert history[-1, 0] == pytest.approx(history[-1, 1], rel=0.015)  # measured -0.9 %
    impulse = history.sum(axis=0)  # equal steps: the sums stand for the impulses
    assert impulse[0] == pytest.approx(impulse[1], rel=0.02)  # measured +1.3 %


def test_ghost_pressure_load_of_a_repelling_wall_adds_the_repulsions_push():
    dx, r0_factor = 1.0 / 20, 1.0  # the lattice's first column (0.5 dx from a wall) is repelled
    effects = {"artificial_viscosity": {}, "mirror_particles": {}, "wall_repulsion": {"r0_factor": r0_factor}}
    solver = PlanarSolver(closed_box(20, p=2.0, effects=effects))
    f = solver.fields()
    pressure = float(np.mean(f["p"]))
    strength = 1.4 * 0.4 * float(f["e"].max())  # D = c0_max^2
    r, r0 = 0.5 * dx, r0_factor * dx
    column = f["x"] < dx
    push = float(np.sum(f["m"][column])) * strength * ((r0 / r) ** 12 - (r0 / r) ** 4) / r
    assert push > pressure  # the repulsion weighs in the load
    for name in ("left", "right", "bottom", "top"):
        assert solver.wall_load(name) == pytest.approx(pressure + push, rel=1e-9)


@pytest.mark.slow
def test_a_repelling_pistons_load_does_the_work_it_gives_the_gas():
    t_end, dx = 0.3, 1.0 / 200
    height = 10 * dx
    effects = {"artificial_viscosity": {}, "mirror_particles": {}, "wall_repulsion": {"r0_factor": 0.8}}
    config = PlanarConfig(
        blocks=(GasBlock(0.0, 1.0, 0.0, height, GAS.rho, GAS.p),),
        spacing=dx,
        walls=end_walls(0.0, 1.0, moving_left=True),
        periodic={"y": (0.0, height)},
        effects=effects,
    )
    solver = PlanarSolver(config)
    path = WallPath.linear(0.0, t_end, 0.0, PISTON_SPEED * t_end, PISTON_SPEED, PISTON_SPEED)
    solver.advance(t_end, walls={"left": path})
    d = solver.diagnostics()
    behind = piston_shock(GAS, PISTON_SPEED, gamma=1.4, gas_side="right").behind
    pressure_work = behind.p * height * PISTON_SPEED * t_end
    assert d["wall_work_left"] > 1.1 * pressure_work  # the repulsion's share: measured +21 %
    # measured -2.1 %: the mirror pairs' viscosity, which the ghost-pressure load leaves out
    # (-0.5 % without the repulsion); the load without the repulsion's push: -17 %
    assert d["wall_load_work_left"] == pytest.approx(d["wall_work_left"], rel=0.03)
