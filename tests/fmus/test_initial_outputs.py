"""Every project FMU's outputs are valid from initialization mode on, not only after it.

A master may read outputs in initialization mode, after setting parameters and inputs there:
libcosim does, to settle its connections before the first step. Each case sets parameters and an
input in initialization mode, reads the outputs there, and expects what the FMU reports after
fmi2ExitInitializationMode / fmi3ExitInitializationMode; a value set after a read is followed.
"""

from __future__ import annotations

import json

import pytest

from cosim.fmi import FMU
from fmus.specs import SEED_FLUID_CONFIG, SEED_PLANAR_CONFIG, SPECS


def _fluid_config(p_left):
    config = json.loads(SEED_FLUID_CONFIG)
    config["n_particles"] = 120
    config["regions"][0]["p"] = p_left
    return json.dumps(config)


def _planar_config(p_left):
    config = json.loads(SEED_PLANAR_CONFIG)
    config["spacing"] = 0.0125  # 80 x 8 particles
    config["blocks"][0]["p"] = p_left
    return json.dumps(config)


#: FMU -> (parameters and inputs set first, outputs compared, a change made after a first read,
#: the output that change must move)
CASES = {
    "fsi_fluid": (
        {"config": _fluid_config(1.0e5), "wall_displacement": 0.0},
        ("wall_pressure", "total_energy", "mass", "min_pressure"),
        {"config": _fluid_config(2.0e5)},
        "wall_pressure",
    ),
    "fsi_planar_fluid": (
        {"config": _planar_config(1.0e5), "wall_displacement": 0.0},
        ("wall_pressure", "wall_force", "face_length", "total_energy", "mass"),
        {"config": _planar_config(2.0e5)},
        "wall_pressure",
    ),
    "fsi_structure": (
        {"mass": 0.5, "stiffness": 1.0e5, "damping": 0.01, "x0": 1e-3, "v0": -0.2, "force": 70.0},
        ("displacement", "velocity", "acceleration", "kinetic_energy", "strain_energy"),
        {"force": -30.0},
        "acceleration",
    ),
    "c_structure": (
        {"m": 0.5, "k": 1.0e5, "d": 0.01, "s0": 1e-3, "v0": -0.2, "F": 70.0},
        ("s", "v", "a"),
        {"F": -30.0},
        "a",
    ),
    "c_structure3": (
        {"m": 0.5, "k": 1.0e5, "d": 0.01, "s0": 1e-3, "v0": -0.2, "F": 70.0},
        ("s", "v", "a"),
        {"F": -30.0},
        "a",
    ),
}


def test_every_project_fmu_has_a_case():
    assert set(CASES) == set(SPECS)


@pytest.fixture(scope="module")
def fmus(built_fmus):
    loaded = {name: FMU(path) for name, path in built_fmus.items()}
    yield loaded
    for fmu in loaded.values():
        fmu.close()


def _initializing(fmu, values):
    instance = fmu.instantiate("initial")
    instance.setup(0.0, 1.0)
    instance.enter_initialization()
    instance.set_values(values)
    return instance


@pytest.mark.parametrize("name", sorted(CASES))
def test_outputs_in_initialization_mode_are_the_initial_outputs(fmus, name):
    values, outputs, change, moved = CASES[name]
    instance = _initializing(fmus[name], values)
    try:
        during = instance.get_reals(outputs)
        instance.exit_initialization()
        after = instance.get_reals(outputs)
    finally:
        instance.free()
    assert during == after
    assert during[list(outputs).index(moved)] != 0.0  # the start value of an output is 0

    changed = _initializing(fmus[name], values)
    try:
        first = changed.get_reals([moved])[0]
        changed.set_values(change)
        second = changed.get_reals([moved])[0]
        changed.exit_initialization()
        assert changed.get_reals([moved])[0] == second != first
    finally:
        changed.free()


@pytest.mark.parametrize("name", ["fsi_fluid", "fsi_planar_fluid"])
def test_fluid_wall_pressure_in_initialization_is_the_gas_pressure(fmus, name):
    instance = _initializing(fmus[name], CASES[name][0])
    try:
        [p] = instance.get_reals(["wall_pressure"])
    finally:
        instance.free()
    assert p == pytest.approx(1.0e5, rel=1e-3)  # the gas at rest next to the wall, not 0
