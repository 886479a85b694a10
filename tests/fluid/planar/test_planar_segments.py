"""Finite walls of the planar solver (wall segments, the faces of obstacles): a gas at rest around
an obstacle stays at rest, a closed box with an obstacle conserves mass and energy while a shock
passes it, no particle enters an obstacle, and the line-of-sight rule at the corners."""

import json
import math

import numpy as np
import pytest

from fluid import ConfigError, SimulationError
from fluid.planar import GasBlock, PlanarConfig, PlanarSolver, PlanarWall, obstacle_walls
from fluid.planar.geometry import segment_arrays
from fluid.planar.problems import end_walls
from fluid.planar.segments import crosses, nearest_point

BOX_WALLS = end_walls(0.0, 1.0) + (
    PlanarWall("bottom", (0.0, 0.0), (0.0, 1.0)),
    PlanarWall("top", (0.0, 0.4), (0.0, -1.0)),
)
OBSTACLE = (0.5, 0.6, 0.15, 0.25)
WITH_REPULSION = {
    "artificial_viscosity": {},
    "mirror_particles": {},
    "variable_smoothing_length": {},
    "wall_repulsion": {},
}


def blocks_around(obstacle, height, left=None, right=None, split=None):
    """Gas blocks tiling [0, 1] x [0, height] around the obstacle rectangle: uniform ``right``
    (rho, p, u) with ``left`` for x < ``split``."""
    x0, x1, y0, y1 = obstacle
    right = right or {"rho": 1.0, "p": 1.0}
    parts = [(x1, 1.0, 0.0, height), (x0, x1, 0.0, y0), (x0, x1, y1, height)]
    parts += [(split, x0, 0.0, height), (0.0, split, 0.0, height)] if split else [(0.0, x0, 0.0, height)]
    return tuple(GasBlock(*part, **(left if split and part[1] == split else right)) for part in parts)


@pytest.mark.parametrize(
    "obstacle, periodic",
    [
        (OBSTACLE, False),  # inside a closed box
        ((0.4, 0.6, 0.025, 0.15), True),  # next to the period's end: mirrors of periodic images
    ],
)
def test_gas_at_rest_around_an_obstacle_stays_at_rest(obstacle, periodic):
    walls = (end_walls(0.0, 1.0) if periodic else BOX_WALLS) + obstacle_walls("block", *obstacle)
    config = PlanarConfig(
        blocks=blocks_around(obstacle, 0.4),
        spacing=0.025,
        walls=walls,
        periodic={"y": (0.0, 0.4)} if periodic else {},
        effects=WITH_REPULSION,
    )
    solver = PlanarSolver(config)
    start, f = solver.diagnostics(), solver.fields()
    pressure = float(np.mean(f["p"]))
    # every particle, next to a convex corner too, sees a complete support
    assert np.allclose(f["p"], pressure, rtol=1e-12, atol=0.0)
    for wall in config.walls:
        assert solver.wall_pressure(wall.name) == pytest.approx(pressure, rel=1e-9)
    solver.advance(0.2)
    end, f = solver.diagnostics(), solver.fields()
    assert end["mass"] == start["mass"]
    assert abs(end["total_energy"] / start["total_energy"] - 1.0) < 1e-12
    assert np.abs(np.hypot(f["u"], f["v"])).max() < 1e-10
    assert end["particles_outside"] == 0


def test_a_shock_passing_an_obstacle_in_a_closed_box_conserves_mass_and_energy():
    """A 4:1 shock tube in a closed box, the shock passing an obstacle and reflecting from the
    end wall (measured: +3.1e-5 at t = 0.6, like the box without the obstacle)."""
    config = PlanarConfig(
        blocks=blocks_around(OBSTACLE, 0.4, left={"rho": 1.0, "p": 1.0}, right={"rho": 0.5, "p": 0.25}, split=0.3),
        spacing=0.025,
        walls=BOX_WALLS + obstacle_walls("block", *OBSTACLE),
    )
    solver = PlanarSolver(config)
    start = solver.diagnostics()
    solver.advance(0.6)
    end = solver.diagnostics()
    assert end["mass"] == start["mass"]
    assert abs(end["total_energy"] / start["total_energy"] - 1.0) < 1e-4
    assert end["particles_outside"] == 0
    # the flow went round the obstacle: gas behind it moved across the channel
    assert np.abs(solver.fields()["v"]).max() > 0.05
    for face in ("left", "right", "top", "bottom"):  # a fixed wall does no work (to round-off)
        assert abs(end[f"wall_work_block_{face}"]) < 1e-8 * start["total_energy"]


def test_no_particle_enters_an_obstacle_a_gas_is_thrown_at():
    """A stream at twice its sound speed hits an obstacle's face and corners in a channel open
    downstream: the mirrors and the repulsion (27) of its faces and vertices keep every particle
    out, at every step."""
    speed = 2.0 * math.sqrt(1.4)
    config = PlanarConfig(
        blocks=blocks_around(OBSTACLE, 0.4, right={"rho": 1.0, "p": 1.0, "u": -speed}),
        spacing=0.025,
        walls=BOX_WALLS[:1] + BOX_WALLS[2:] + obstacle_walls("block", *OBSTACLE),  # free at x = 1
        effects=WITH_REPULSION,
    )
    solver = PlanarSolver(config)
    x0, x1, y0, y1 = OBSTACLE
    closest = math.inf
    for k in range(1, 11):
        solver.advance(0.01 * k)  # each step checks that no particle is inside a solid
        f = solver.fields()
        gap = np.hypot(
            np.maximum(0.0, np.maximum(x0 - f["x"], f["x"] - x1)), np.maximum(0.0, np.maximum(y0 - f["y"], f["y"] - y1))
        )
        closest = min(closest, float(gap.min()))
    d = solver.diagnostics()
    assert d["particles_outside"] == 0 and closest > 0.0
    assert d["wall_impulse_x_block_right"] > 0.0  # the face the stream hits pushed it back (+x)


CORNER = (0.0, 1.0, 0.0, 1.0)


def unit_square():
    walls = obstacle_walls("b", *CORNER)
    return np.array([(*w.point, *w.normal, 0.0) for w in walls]), np.array(segment_arrays(walls))


@pytest.mark.parametrize("corner", [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
def test_a_line_through_a_vertex_crosses_one_face_into_the_solid_and_none_past_it(corner):
    """On a lattice, particles sit on a corner's diagonals: the lines through the vertex decide."""
    walls, segments = unit_square()
    c = np.array(corner)
    out = (c - 0.5) * 0.5  # from the vertex, diagonally away from the square
    into = [crosses(*(c + out), *(c - out), walls, segments, w) for w in range(4)]
    assert sum(into) == 1  # into the solid through the vertex: through exactly one face
    past_a, past_b = c + out * np.array([1.0, -1.0]), c + out * np.array([-1.0, 1.0])  # beside either face
    assert not any(crosses(*past_a, *past_b, walls, segments, w) for w in range(4))
    assert not any(crosses(*past_b, *past_a, walls, segments, w) for w in range(4))


def test_a_vertex_repels_radially_and_a_face_along_its_normal():
    arrays, segments = unit_square()
    wedge = (1.1, 1.2)  # beyond the vertex (1, 1): the top face, which starts there, repels from it
    points = [nearest_point(*wedge, arrays, segments, w) for w in range(4)]
    assert [p[2] for p in points] == [False, False, True, False]
    assert points[2][:2] == pytest.approx((1.0, 1.0))
    above = nearest_point(0.3, 1.2, arrays, segments, 2)
    assert above == pytest.approx((0.3, 1.0, True))


@pytest.mark.parametrize(
    "extra, message",
    [
        ({"span": [1.0, 0.0], "depth": 1.0}, "walls['s'].span = [1.0, 0.0]: allowed is [s0, s1] with s0 < s1"),
        ({"depth": 1.0}, "walls['s'].depth = 1.0: allowed only with a span"),
        ({"span": [0.0, 1.0]}, "walls['s'].depth = None: allowed is a finite number > 0"),
        (
            {"span": [0.0, 1.0], "depth": 1.0, "motion": "moving"},
            "walls['s'].motion = 'moving' with a span: allowed is 'fixed'",
        ),
    ],
)
def test_bad_finite_walls_are_refused_naming_the_key(extra, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace("[", r"\[").replace(".", r"\.")):
        PlanarWall.from_mapping({"name": "s", "point": [0.0, 0.0], "normal": [1.0, 0.0], **extra})


def test_a_block_inside_an_obstacle_or_an_obstacle_behind_a_wall_is_refused():
    with pytest.raises(ConfigError, match="outside the solid behind its segment"):
        PlanarConfig(
            blocks=(GasBlock(0.0, 1.0, 0.0, 0.4, 1.0, 1.0),), spacing=0.025, walls=obstacle_walls("b", *OBSTACLE)
        )
    with pytest.raises(ConfigError, match="its solid reaches behind wall 'left'"):
        PlanarConfig(
            blocks=(GasBlock(0.7, 1.0, 0.0, 0.4, 1.0, 1.0),),
            spacing=0.025,
            walls=(PlanarWall("left", (0.55, 0.0), (1.0, 0.0)),) + obstacle_walls("b", *OBSTACLE),
        )
    with pytest.raises(ConfigError, match="obstacle 'b'"):
        obstacle_walls("b", 0.6, 0.5, 0.0, 1.0)


def test_threads_with_finite_walls_are_refused_naming_both():
    with pytest.raises(ConfigError, match=r"threads = 2 with finite walls \['b_.*allowed is threads = 1"):
        PlanarConfig(
            blocks=blocks_around(OBSTACLE, 0.4),
            spacing=0.025,
            walls=BOX_WALLS + obstacle_walls("b", *OBSTACLE),
            threads=2,
        )


def test_finite_walls_round_trip_through_plain_data():
    config = PlanarConfig(
        blocks=blocks_around(OBSTACLE, 0.4), spacing=0.025, walls=BOX_WALLS + obstacle_walls("block", *OBSTACLE)
    )
    data = json.loads(json.dumps(config.to_mapping()))
    assert PlanarConfig.from_mapping(data) == config
    assert "span" not in data["walls"][0] and data["walls"][-1]["span"] == [0.0, 0.1]


def test_a_particle_reaching_into_an_obstacle_stops_the_run_naming_the_face_and_cause():
    config = PlanarConfig(
        blocks=blocks_around(OBSTACLE, 0.4, right={"rho": 1.0, "p": 1.0, "u": -2.0}),
        spacing=0.025,
        walls=BOX_WALLS[2:] + obstacle_walls("block", *OBSTACLE),  # free at both ends
        effects={"variable_smoothing_length": {}},  # no mirror ghosts, no repulsion: nothing holds the gas
    )
    with pytest.raises(
        SimulationError,
        match=r"impermeability lost: a particle is inside the solid behind wall 'block_right' .* "
        r"Likely cause: it is inside the solid behind the fixed wall 'block_right' .*effect wall_repulsion",
    ):
        PlanarSolver(config).advance(0.05)
