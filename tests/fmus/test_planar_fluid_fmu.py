"""fsi_planar_fluid: driven by fmpy with a prescribed piston motion it equals fluid.planar driven
directly; its state restores bit for bit; a bad configuration is refused with its reason."""

from __future__ import annotations

import json
import math
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmu_test_support import open_slave

from fluid import WallPath
from fluid.planar import PlanarConfig, PlanarSolver
from fmus.build import build_python_fmu
from fmus.specs import PLANAR_FLUID, SEED_PLANAR_CONFIG

H = 1.0e-5
#: the seed channel at 20 mm spacing, 0.32 m high (800 particles): a fast FMU
CONFIG = json.dumps(
    {
        **json.loads(SEED_PLANAR_CONFIG),
        "spacing": 0.02,
        "blocks": [dict(b, y_end=0.32) for b in json.loads(SEED_PLANAR_CONFIG)["blocks"]],
        "periodic": {"y": [0.0, 0.32]},
    }
)
OUTPUTS = ("wall_pressure", "wall_force", "face_length", "total_energy", "mass", "momentum", "min_density", "wall_work")


def wall(t):
    """Prescribed piston motion q(t) [m] and its velocity [m/s]: pushed into the gas and back."""
    w = 2.0 * math.pi * 5.0e3
    return 2.0e-4 * math.sin(w * t), 2.0e-4 * w * math.cos(w * t)


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    path = build_python_fmu(
        Path(__file__).parents[2] / "fmus" / "planar_fluid_fmu.py", tmp_path_factory.mktemp("planar_fmu"), PLANAR_FLUID
    )
    return fmpy.extract(str(path), str(tmp_path_factory.mktemp("planar_unzipped")))


class Slave:
    """The FMU with its log recorded (``fmu_test_support``), addressed through its own spec."""

    def __init__(self, folder):
        self.logged = open_slave(Path(folder), PLANAR_FLUID.name)
        self.fmu = self.logged.fmu

    def vr(self, name):
        return [PLANAR_FLUID.value_reference(name)]

    def initialize(self, **strings):
        self.fmu.setupExperiment(startTime=0.0)
        for name, value in strings.items():
            self.fmu.setString(self.vr(name), [value])
        q, v = wall(0.0)
        self.fmu.setReal(self.vr("wall_displacement") + self.vr("wall_velocity"), [q, v])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def run(self, first, n):
        rows = []
        for k in range(first, first + n):
            q, v = wall(k * H + H)
            self.fmu.setReal(self.vr("wall_displacement") + self.vr("wall_velocity"), [q, v])
            self.fmu.doStep(k * H, H)
            rows.append(self.fmu.getReal([PLANAR_FLUID.value_reference(o) for o in OUTPUTS]))
        return np.array(rows)


@pytest.fixture
def slave(unzipped):
    s = Slave(unzipped)
    yield s
    s.fmu.freeInstance()


def direct_run(n):
    solver = PlanarSolver(PlanarConfig.from_mapping(json.loads(CONFIG)))
    length = solver.face_length("piston")
    q0, v0 = wall(0.0)
    rows = []
    for k in range(n):
        q1, v1 = wall(k * H + H)
        path = WallPath.linear(solver.t, k * H + H, q0, q1, v0, v1)  # as the FMU builds it
        solver.advance(k * H + H, walls={"piston": path})
        q0, v0 = q1, v1
        d = solver.diagnostics()
        load = solver.wall_load("piston")
        rows.append(
            [
                load / length,
                load,
                length,
                d["total_energy"] / length,
                d["mass"] / length,
                d["momentum_x"] / length,
                d["min_rho"],
                d["wall_work_piston"] / length,
            ]
        )
    return np.array(rows)


def test_fmu_equals_the_planar_solver_driven_directly(slave):
    slave.initialize(config=CONFIG)
    got = slave.run(0, 20)
    assert np.array_equal(got, direct_run(20))
    assert got[0, 2] == pytest.approx(0.32)  # the piston's face: the channel's height
    assert np.allclose(got[:, 1], got[:, 0] * 0.32)


def test_restored_state_repeats_bit_for_bit(slave):
    slave.initialize(config=CONFIG)
    slave.run(0, 5)
    state = slave.fmu.getFMUstate()
    first = slave.run(5, 5)
    slave.fmu.setFMUstate(state)
    again = slave.run(5, 5)
    slave.fmu.freeFMUstate(state)
    assert np.array_equal(first, again)


def test_a_configuration_without_a_piston_is_refused(slave):
    mapping = json.loads(CONFIG)
    mapping["walls"][0]["motion"] = "fixed"
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.setString(slave.vr("config"), [json.dumps(mapping)])
    slave.fmu.enterInitializationMode()
    with pytest.raises(Exception, match="fmi2ExitInitializationMode failed with status 3"):
        slave.fmu.exitInitializationMode()
    assert any("config has 0 moving walls []: allowed is exactly one" in message for message in slave.logged.errors())
