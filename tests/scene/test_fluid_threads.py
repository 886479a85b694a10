"""``fluid.threads``: the kernels' threads, one option of both solvers (``fluid.config.OPTIONS``),
handed to the fluid FMU's configuration in 1D and 2D and refused, by ``cosim plan``, with the
obstacles of a 2D channel (finite walls: their pair loops run serially)."""

import json

import numpy as np
import pytest
from scene_testing import ROOT, SEED

import fluid
from cosim.api import simulate
from cosim.cli import main
from cosim.errors import ScenarioError
from cosim.plan import build_plan
from cosim.scenario import load_scenario, reference_table
from fluid.config import OPTIONS
from fluid.planar import PlanarConfig

PLANAR_SEED = ROOT / "scenarios" / "seed_piston_2d.yaml"
OBSTACLE_SCENE = ROOT / "scenarios" / "shock_obstacle_2d.yaml"
THREADS = next(param for param in OPTIONS if param.name == "threads")


def fmu_config(path, *overrides):
    plan = build_plan(load_scenario(path, list(overrides)), build=False)
    plan.close()
    return json.loads(plan.fluid.parameters["config"])


def test_the_schema_derives_threads_from_the_fluid_package_s_declaration():
    row = next(line for line in reference_table().splitlines() if "`fluid.threads`" in line)
    assert THREADS.doc in row
    assert load_scenario(SEED).data["fluid"]["threads"] == THREADS.default == 1
    with pytest.raises(ScenarioError, match=r"fluid\.threads: 0 .*allowed"):
        load_scenario(SEED, ["fluid.threads=0"])


@pytest.mark.parametrize(
    "path, read", [(SEED, fluid.FluidConfig.from_mapping), (PLANAR_SEED, PlanarConfig.from_mapping)]
)
def test_threads_reach_the_fluid_fmu_of_either_dimension(path, read):
    assert read(fmu_config(path, "fluid.threads=2")).threads == 2
    assert read(fmu_config(path)).threads == 1


def test_threads_with_obstacles_are_refused_by_cosim_plan_naming_both_keys(capsys):
    assert fmu_config(OBSTACLE_SCENE)["threads"] == 1  # the scene itself, serial, is valid
    assert main(["plan", str(OBSTACLE_SCENE), "--set", "fluid.threads=2", "--no-estimate"]) != 0
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    line = next(line for line in (out + err).splitlines() if "fluid.threads" in line)
    assert "fluid.threads: 2 with 1 obstacle(s) in fluid.obstacles" in line
    assert "allowed: threads 1 with obstacles" in line and "threads > 1 without obstacles" in line


@pytest.mark.slow
def test_a_threaded_2d_run_equals_the_serial_one_to_round_off():
    """Ten coupling steps of the 2D seed scene on 2 threads and serially, through the planar fluid
    FMU: the pressure on the piston, the FMU's output, equal to round-off (measured: 1.3e-15 of it).
    The displacement and the force are not the measure: they follow p - p_ambient, 4e-5 of p here,
    in which the pressure's round-off is 2.5e4 times larger (measured: 3e-11 of the force)."""
    runs = [
        simulate(
            PLANAR_SEED,
            {"end_time": 1.0e-4, "fluid.n_particles": 30, "output.snapshot_times": [], "fluid.threads": threads},
        )
        for threads in (1, 2)
    ]
    serial, threaded = (run.arrays["interface/pressure"] for run in runs)
    assert serial.shape == threaded.shape == (11,)
    assert np.abs(serial - serial[0]).max() > 1e-2  # the pressure changes over the run
    assert np.abs(threaded - serial).max() <= 1e-14 * np.abs(serial).max()
