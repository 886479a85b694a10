"""A 2D scene 1D cannot describe: the seed's shock passing a block in its channel before the
piston (``scenarios/shock_obstacle_2d.yaml``): its schema, its plan, and a short run."""

import json

import numpy as np
import pytest
from scene_testing import ROOT, SEED

from cosim.api import simulate
from cosim.errors import ScenarioError
from cosim.plan import build_plan
from cosim.plots import plot_results
from cosim.scenario import load_scenario, reference_table
from fluid.planar import PlanarConfig

OBSTACLE_SCENE = ROOT / "scenarios" / "shock_obstacle_2d.yaml"
NO_BLOCK = {"fluid.obstacles": [], "fluid.obstacle_repulsion": None}


def problems_of(*overrides, path=OBSTACLE_SCENE):
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, overrides)
    return info.value.problems


def test_the_reference_documents_the_obstacles_and_the_channel_height():
    table = reference_table()
    assert "fluid.obstacles" in table and "fluid.channel_height" in table and "fluid.obstacle_repulsion" in table


def test_the_plan_tiles_the_channel_round_the_block_and_gives_it_four_fixed_faces():
    plan = build_plan(load_scenario(OBSTACLE_SCENE, ["fluid.n_particles=100"]), build=False)
    plan.close()
    config = PlanarConfig.from_mapping(json.loads(plan.fluid.parameters["config"]))
    assert config.spacing == pytest.approx(0.01)
    assert config.periodic == {"y": (0.0, pytest.approx(0.48))}  # the height whatever the resolution
    area = sum((b.x_end - b.x_start) * (b.y_end - b.y_start) for b in config.blocks)
    assert area == pytest.approx(1.0 * 0.48 - 0.1 * 0.12)
    faces = [w for w in config.walls if w.span is not None]
    assert sorted(w.name for w in faces) == [f"obstacle0_{s}" for s in ("bottom", "left", "right", "top")]
    assert all(w.motion == "fixed" and w.depth > 0 for w in faces)
    assert "obstacle_repulsion" in config.effects and "wall_repulsion" not in config.effects


@pytest.mark.parametrize(
    "overrides, key",
    [
        (("fluid.obstacles=[{x_start: 0.2, x_end: 0.3, y_start: 0.4, y_end: 0.6}]",), "fluid.obstacles[0].y_start"),
        (("fluid.obstacles=[{x_start: 0.205, x_end: 0.3, y_start: 0.1, y_end: 0.2}]",), "fluid.obstacles[0].x_start"),
        (
            (
                "fluid.obstacles=[{x_start: 0.2, x_end: 0.3, y_start: 0.1, y_end: 0.2}, "
                "{x_start: 0.26, x_end: 0.4, y_start: 0.14, y_end: 0.3}]",
            ),
            "fluid.obstacles[1]",
        ),
        (("fluid.channel_height=0.47",), "fluid.channel_height"),  # not whole spacings of 20 mm
        (("fluid.channel_rows=24",), "fluid.channel_height"),  # both
    ],
)
def test_what_an_obstacle_scene_cannot_state_is_refused_naming_the_key(overrides, key):
    problems = problems_of(*overrides)
    assert any(p.startswith(key) for p in problems), problems


@pytest.mark.parametrize(
    "overrides, key",
    [
        (("fluid.obstacles=[{x_start: 0.2, x_end: 0.3, y_start: 0.1, y_end: 0.2}]",), "fluid.obstacles"),
        (("fluid.channel_height=0.2",), "fluid.channel_height"),
        (("fluid.obstacle_repulsion={}",), "fluid.obstacle_repulsion"),
    ],
)
def test_a_1d_scene_refuses_the_channel_keys(overrides, key):
    problems = problems_of(*overrides, path=SEED)
    assert any(p.startswith(key) for p in problems), problems


@pytest.mark.slow
def test_the_block_holds_back_the_shock_the_piston_takes_and_cosim_plot_draws_the_plane(tmp_path):
    """20 mm, to 1.5 ms: the block reflects part of the shock, so the piston is pushed less than in
    the same channel without it (measured: 2.14 against 2.56 mm); no particle enters the block."""
    end = {"end_time": 1.5e-3}
    block = simulate(OBSTACLE_SCENE, {**end, "output.snapshot_times": [0.5e-3]}, output=tmp_path / "block.h5")
    free = simulate(OBSTACLE_SCENE, {**end, "output.snapshot_times": [], **NO_BLOCK})
    q_block, q_free = (np.abs(r.arrays["interface/displacement"]).max() for r in (block, free))
    assert q_free > 2e-3
    assert q_block < 0.9 * q_free
    assert block.arrays["diagnostics/fluid/particles_outside"].max() == 0
    x, y = block.arrays["fluid/x"][0], block.arrays["fluid/y"][0]
    assert not np.any((x > 0.2) & (x < 0.3) & (y > 0.18) & (y < 0.3))
    written = plot_results(tmp_path / "block.h5", tmp_path)
    assert sorted(p.name for p in written) == ["block_fluid_t0.5ms.png", "block_piston.png"]
