"""fsi_fluid: driven by fmpy with a prescribed wall motion it equals fluid/ driven directly."""

from __future__ import annotations

import json
import math

import fmpy
import h5py
import numpy as np
import psutil
import pytest
from fmu_test_support import FMI2_ERROR, call_status, open_slave

from fluid import FluidConfig, SPHSolver, WallPath
from fmus.native import sanitizer
from fmus.specs import SEED_FLUID_CONFIG

H = 1.0e-5
N_PARTICLES = 120
CONFIG = json.dumps(dict(json.loads(SEED_FLUID_CONFIG), n_particles=N_PARTICLES))
OUTPUTS = (
    "wall_pressure",
    "total_energy",
    "mass",
    "momentum",
    "min_density",
    "min_pressure",
    "min_energy",
    "wall_work",
    "mean_wall_pressure",
    "wall_density",
)
PATHS = {"linear": WallPath.linear, "hermite": WallPath.hermite}


def wall(t):
    """Prescribed piston motion q(t) [m] and its velocity [m/s]: pushed into the gas and back."""
    w = 2.0 * math.pi * 5.0e3
    return 2.0e-4 * math.sin(w * t), 2.0e-4 * w * math.cos(w * t)


def direct_run(n_steps, wall_motion="linear", snapshot_times=(), config=CONFIG, motion=wall):
    """fluid/ driven the way the FMU contract says: outputs after each step, snapshots cut exactly."""
    solver = SPHSolver(FluidConfig.from_mapping(json.loads(config)))
    moving = solver.config.left_wall == "moving"
    x_wall = solver.wall_position("left")[0]
    snapshots = {t: solver.fields() for t in snapshot_times if t == 0.0}
    q0, v0 = motion(0.0)
    rows = []
    for n in range(n_steps):
        t1 = n * H + H
        t0, impulse = solver.t, solver.wall_pressure_impulse("left")
        q1, v1 = motion(t1)
        path = PATHS[wall_motion](solver.t, t1, x_wall + q0, x_wall + q1, v0, v1) if moving else None
        for stop in [t for t in snapshot_times if solver.t < t < t1] + [t1]:
            solver.advance(stop, left=path)
            if stop in snapshot_times:
                snapshots[stop] = solver.fields()
        q0, v0 = q1, v1
        d = solver.diagnostics()
        rows.append(
            [
                solver.wall_pressure("left"),
                d["total_energy"],
                d["mass"],
                d["momentum"],
                d["min_rho"],
                d["min_p"],
                d["min_e"],
                d["wall_work_left"],
                (solver.wall_pressure_impulse("left") - impulse) / (t1 - t0)
                if moving
                else solver.wall_pressure("left"),
                solver.wall_density("left"),
            ]
        )
    return np.array(rows), snapshots


def fmu_run(slave, first_step, n_steps, motion=wall):
    rows = []
    for n in range(first_step, first_step + n_steps):
        q, v = motion(n * H + H)
        slave.set(wall_displacement=q, wall_velocity=v)
        slave.fmu.doStep(n * H, H)
        rows.append(slave.real(*OUTPUTS))
    return np.array(rows)


@pytest.fixture
def fluid(unzipped):
    slave = open_slave(unzipped["fsi_fluid"], "fsi_fluid")
    yield slave
    slave.free()


def start(slave, **parameters):
    q, v = wall(0.0)
    slave.initialize(config=CONFIG, wall_displacement=q, wall_velocity=v, **parameters)
    return slave


@pytest.mark.parametrize("wall_motion", ["linear", "hermite"])
def test_fmu_equals_fluid_driven_directly(fluid, wall_motion):
    got = fmu_run(start(fluid, wall_motion=wall_motion), 0, 25)
    expected, _ = direct_run(25, wall_motion)
    np.testing.assert_array_equal(got, expected)
    assert fluid.integer("steps")[0] > 25, "the FMU sub-cycles with its own CFL steps"


def test_runs_under_fmpy_simulate_fmu(built_fmus):
    result = fmpy.simulate_fmu(
        str(built_fmus["fsi_fluid"]), stop_time=10 * H, output_interval=H, start_values={"config": CONFIG}
    )
    at_rest, _ = direct_run(10, motion=lambda t: (0.0, 0.0))
    np.testing.assert_array_equal(result["wall_pressure"][1:], at_rest[:, 0])


def test_snapshots_are_cut_at_the_requested_times(fluid, tmp_path):
    times = (0.0, 2.5e-5, 1.0e-4)
    path = tmp_path / "snapshots.h5"
    start(fluid, snapshot_times="0, 2.5e-5 1e-4", snapshot_file=str(path))
    fmu_run(fluid, 0, 12)
    fluid.fmu.terminate()
    _, expected = direct_run(12, snapshot_times=times)
    with h5py.File(path, "r") as f:
        group = f["snapshots"]
        assert list(group["requested_time"][:]) == list(times)
        assert list(group["time"][:]) == list(times)
        assert group["recorded"][:].all()
        assert group.attrs["time_policy"] == "exact" and group["x"].shape == (3, N_PARTICLES)
        for k, t in enumerate(times):
            for name in ("x", "rho", "u", "p", "e"):
                np.testing.assert_array_equal(group[name][k], expected[t][name])


def test_rollback_rewrites_snapshots_instead_of_duplicating_them(fluid, tmp_path):
    path = tmp_path / "snapshots.h5"
    start(fluid, snapshot_times="2.5e-5", snapshot_file=str(path))
    fmu_run(fluid, 0, 2)
    before_snapshot = fluid.fmu.getFMUstate()
    fmu_run(fluid, 2, 2)
    after_snapshot = fluid.fmu.getFMUstate()
    with h5py.File(path, "r") as f:
        first_branch = f["snapshots/x"][0].copy()
        assert f["snapshots/recorded"][0]

    fluid.fmu.setFMUstate(before_snapshot)
    with h5py.File(path, "r") as f:
        assert not f["snapshots/recorded"][0] and math.isnan(f["snapshots/time"][0]), "abandoned snapshot"
    other_wall = lambda t: (0.5 * wall(t)[0], 0.5 * wall(t)[1])  # noqa: E731
    fmu_run(fluid, 2, 2, motion=other_wall)
    with h5py.File(path, "r") as f:
        second_branch = f["snapshots/x"][0].copy()
        assert f["snapshots/x"].shape == (1, N_PARTICLES) and f["snapshots/recorded"][0]
    assert not np.array_equal(first_branch, second_branch)

    fluid.fmu.setFMUstate(after_snapshot)
    with h5py.File(path, "r") as f:
        np.testing.assert_array_equal(f["snapshots/x"][0], first_branch)
    for state in (before_snapshot, after_snapshot):
        fluid.fmu.freeFMUstate(state)


def test_save_step_restore_step_is_bit_identical(fluid):
    start(fluid)
    fmu_run(fluid, 0, 5)
    saved = fluid.fmu.getFMUstate()
    first = fmu_run(fluid, 5, 10)
    steps_first = fluid.integer("steps")
    fluid.fmu.setFMUstate(saved)
    fmu_run(fluid, 5, 4, motion=lambda t: (0.0, 0.0))
    fluid.fmu.setFMUstate(saved)
    again = fmu_run(fluid, 5, 10)
    fluid.fmu.freeFMUstate(saved)
    np.testing.assert_array_equal(again, first)
    assert fluid.integer("steps") == steps_first


@pytest.mark.slow
@pytest.mark.skipif(bool(sanitizer()), reason="AddressSanitizer's quarantine keeps freed memory resident")
def test_memory_is_flat_over_100k_save_restore_cycles(fluid):
    start(fluid)
    fmu_run(fluid, 0, 2)
    fmu = fluid.fmu

    def cycles(count):
        for _ in range(count):
            state = fmu.getFMUstate()
            fmu.setFMUstate(state)
            fmu.freeFMUstate(state)
        return psutil.Process().memory_info().rss

    # one leaked state holds 7 particle arrays of 120 doubles plus the variables (~8 kB): 100k
    # leaked states would be ~800 MB; 8 MB is allocator noise
    baseline = cycles(10_000)
    assert cycles(100_000) - baseline < 8 * 2**20


def test_without_a_moving_wall_the_inputs_have_no_effect(fluid):
    fixed = json.dumps(dict(json.loads(CONFIG), left_wall="fixed"))
    fluid.initialize(config=fixed)
    got = fmu_run(fluid, 0, 5)
    expected, _ = direct_run(5, config=fixed, motion=lambda t: (0.0, 0.0))
    np.testing.assert_array_equal(got[:, :7], expected[:, :7])


INVALID = [
    ({"config": "{regions: 1"}, "parameter config = '{regions: 1' is not allowed"),
    ({"config": json.dumps(dict(json.loads(CONFIG), kernal="quartic"))}, "'kernal'"),
    ({"config": json.dumps(dict(json.loads(CONFIG), n_particles=1))}, "n_particles = 1"),
    ({"config": json.dumps(dict(json.loads(CONFIG), right_wall="moving"))}, "at most one moving wall"),
    ({"snapshot_times": "1e-5, 5e-6", "snapshot_file": "x.h5"}, "parameter snapshot_times = '1e-5, 5e-6'"),
    ({"snapshot_times": "1e-5"}, "parameter snapshot_file = '' is not allowed"),
    ({"wall_motion": "spline"}, "parameter wall_motion = 'spline' is not allowed"),
]


@pytest.mark.parametrize("parameters,expected", INVALID, ids=[e for _, e in INVALID])
def test_invalid_parameters_give_fmi2error_naming_them(fluid, parameters, expected):
    fluid.fmu.setupExperiment(startTime=0.0)
    fluid.set(**dict({"config": CONFIG}, **parameters))
    fluid.fmu.enterInitializationMode()
    assert call_status(fluid.fmu.exitInitializationMode) == FMI2_ERROR
    assert any(expected in message and "allowed" in message for message in fluid.errors()), fluid.errors()


def test_non_finite_wall_input_gives_fmi2error(fluid):
    start(fluid)
    fluid.set(wall_velocity=float("nan"))
    assert call_status(fluid.fmu.doStep, 0.0, H) == FMI2_ERROR
    assert "input wall_velocity = nan is not allowed" in fluid.errors()[0]
