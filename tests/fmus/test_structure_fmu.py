"""fsi_structure: the FMU reproduces structure/ exactly, restores bit for bit, refuses bad input."""

from __future__ import annotations

import ctypes
import json
import math

import fmpy
import numpy as np
import psutil
import pytest
from fmpy.fmi2 import fmi2FMUstate
from fmu_test_support import FMI2_DISCARD, FMI2_ERROR, call_status, open_slave

from fmus.native import sanitizer
from fmus.specs import SEED_FLUID_CONFIG, STRUCTURE
from structure import CubicSpringModel, HHTStepper, kinetic_energy, piston_model, strain_energy

H = 1.0e-4
PISTON = dict(
    mass=0.5,
    damping=0.01,
    stiffness=1.0e5,
    stiffness_cubic=0.0,
    alpha=-0.05,
    x0=1e-3,
    v0=-0.2,
    max_step=2.5e-5,
    newton_tol=1e-10,
    newton_max_iter=25,
)
HARDENING = dict(PISTON, stiffness_cubic=4.0e10, x0=2e-3)
OUTPUTS = ("displacement", "velocity", "acceleration", "kinetic_energy", "strain_energy", "damping_work")


def force_at(t):
    return 800.0 * math.sin(2.0e3 * t) + 300.0


def direct_outputs(params, interpolation, n_steps, force=force_at):
    """structure/ stepped the way the FMU contract says, outputs after each step."""
    if params["stiffness_cubic"] == 0.0:
        model = piston_model(params["mass"], params["damping"], params["stiffness"])
    else:
        model = CubicSpringModel(params["mass"], params["damping"], params["stiffness"], params["stiffness_cubic"])
    stepper = HHTStepper(
        model, alpha=params["alpha"], newton_tol=params["newton_tol"], newton_max_iter=params["newton_max_iter"]
    )
    f_prev = force(0.0)
    state = stepper.initial_state(0.0, params["x0"], params["v0"], f_prev)
    rows = []
    for n in range(n_steps):
        t = n * H
        f_end = force(t + H)
        state = stepper.advance(state, t + H, f_prev if interpolation == "linear" else f_end, f_end, params["max_step"])
        f_prev = f_end
        rows.append(
            [
                state.q[0],
                state.v[0],
                model.equilibrium_acceleration(state.q, state.v, f_end)[0],
                kinetic_energy(model, state),
                strain_energy(model, state),
                state.damping_work,
            ]
        )
    return np.array(rows)


def fmu_outputs(slave, n_steps, force=force_at):
    rows = []
    for n in range(n_steps):
        t = n * H
        slave.set(force=force(t + H))
        slave.fmu.doStep(t, H)
        rows.append(slave.real(*OUTPUTS))
    return np.array(rows)


@pytest.fixture
def structure(unzipped):
    slave = open_slave(unzipped["fsi_structure"], "fsi_structure")
    yield slave
    slave.free()


def initialized(slave, params, interpolation="linear"):
    slave.fmu.setupExperiment(startTime=0.0)
    slave.set(**params, force_interpolation=interpolation, force=force_at(0.0))
    slave.fmu.enterInitializationMode()
    slave.fmu.exitInitializationMode()
    return slave


@pytest.mark.parametrize("params", [PISTON, HARDENING], ids=["piston", "hardening"])
@pytest.mark.parametrize("interpolation", ["linear", "hold"])
def test_fmu_equals_structure_stepped_directly(structure, params, interpolation):
    got = fmu_outputs(initialized(structure, params, interpolation), 60)
    np.testing.assert_array_equal(got, direct_outputs(params, interpolation, 60))


def test_linear_and_hold_differ_as_the_contract_says(structure):
    linear = direct_outputs(PISTON, "linear", 20)
    hold = direct_outputs(PISTON, "hold", 20)
    assert np.max(np.abs(linear[:, 0] - hold[:, 0])) > 1e-9, "the two input timings must be distinguishable"


def test_acceleration_output_satisfies_eq_28_at_every_communication_point(structure):
    """The published q̈ is m⁻¹(Q − c q̇ − k q) at the step's end, not HHT's a_n ≈ q̈(t_n + αΔt)."""
    params = dict(PISTON, alpha=-0.3)
    rows = fmu_outputs(initialized(structure, params), 30)
    q, v, a = rows[:, 0], rows[:, 1], rows[:, 2]
    forces = np.array([force_at((n + 1) * H) for n in range(30)])
    expected = (forces - params["damping"] * v - params["stiffness"] * q) / params["mass"]
    np.testing.assert_allclose(a, expected, rtol=1e-12, atol=1e-12 * np.max(np.abs(expected)))


def test_initial_outputs_come_from_equilibrium(structure):
    initialized(structure, PISTON)
    q, v, a = structure.real("displacement", "velocity", "acceleration")
    assert (q, v) == (PISTON["x0"], PISTON["v0"])
    expected = (force_at(0.0) - PISTON["damping"] * PISTON["v0"] - PISTON["stiffness"] * PISTON["x0"]) / PISTON["mass"]
    assert a == pytest.approx(expected, rel=1e-14)


def test_runs_under_fmpy_simulate_fmu(built_fmus):
    result = fmpy.simulate_fmu(
        str(built_fmus["fsi_structure"]),
        stop_time=20 * H,
        output_interval=H,
        start_values={"force": 300.0, "x0": 1e-3, "max_step": 2.5e-5},
    )
    assert result["time"][-1] == pytest.approx(20 * H)
    params = dict(PISTON, x0=1e-3, v0=0.0, alpha=-0.05)
    expected = direct_outputs(params, "linear", 20, force=lambda t: 300.0)
    np.testing.assert_allclose(result["displacement"][1:], expected[:, 0], rtol=1e-12, atol=0)


def test_matches_structure_under_libcosim(built_fmus):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(round(H * 1e9))  # libcosim counts nanoseconds
    index = execution.add_local_slave(
        CosimLocalSlave(fmu_path=str(built_fmus["fsi_structure"]), instance_name="structure")
    )
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    vr = STRUCTURE.value_reference
    for name, value in PISTON.items():
        if name == "newton_max_iter":
            execution.integer_initial_value(index, vr(name), value)
        else:
            execution.real_initial_value(index, vr(name), value)
    execution.real_initial_value(index, vr("force"), force_at(0.0))
    rows = []
    for n in range(40):
        override.slave_real_values(index, [vr("force")], [force_at((n + 1) * H)])
        assert execution.step(1)
        rows.append(observer.last_real_values(index, [vr(o) for o in OUTPUTS]))
    expected = direct_outputs(PISTON, "linear", 40)
    # libcosim's own clock (integer ns -> s) may differ from n*H in the last bit: round-off only
    error = np.abs(np.array(rows) - expected).max(axis=0) / np.abs(expected).max(axis=0)
    assert error.max() < 1e-12, dict(zip(OUTPUTS, error))


@pytest.mark.parametrize("params", [PISTON, HARDENING], ids=["piston", "hardening"])
def test_save_step_restore_step_is_bit_identical(structure, params):
    initialized(structure, params)
    fmu_outputs(structure, 7)
    saved = structure.fmu.getFMUstate()
    first = fmu_outputs_from(structure, 7, 12)
    structure.fmu.setFMUstate(saved)
    fmu_outputs_from(structure, 7, 5, force=lambda t: -5e3)  # a different branch...
    structure.fmu.setFMUstate(saved)  # ...abandoned
    again = fmu_outputs_from(structure, 7, 12)
    structure.fmu.freeFMUstate(saved)
    np.testing.assert_array_equal(again, first)


def fmu_outputs_from(slave, start_step, n_steps, force=force_at):
    rows = []
    for n in range(start_step, start_step + n_steps):
        slave.set(force=force((n + 1) * H))
        slave.fmu.doStep(n * H, H)
        rows.append(slave.real(*OUTPUTS, "force"))
    return np.array(rows)


def _rss_after(cycle, count):
    for _ in range(count):
        cycle()
    return psutil.Process().memory_info().rss


@pytest.mark.slow
@pytest.mark.skipif(bool(sanitizer()), reason="AddressSanitizer's quarantine keeps freed memory resident")
def test_memory_is_flat_over_100k_save_restore_cycles(structure):
    initialized(structure, PISTON)
    fmu_outputs(structure, 3)
    fmu = structure.fmu

    def save_restore_free():
        state = fmu.getFMUstate()
        fmu.setFMUstate(state)
        fmu.freeFMUstate(state)

    reused = fmi2FMUstate()

    def save_into_existing_state():  # the leak plain pythonfmu has
        fmu.fmi2GetFMUstate(fmu.component, ctypes.byref(reused))

    # A leaked state (a dict of 18 values plus the solver tuple, ~3 kB) would grow RSS by ~300 MB
    # over 100k cycles; 8 MB leaves room for allocator and interpreter noise only.
    for cycle in (save_restore_free, save_into_existing_state):
        baseline = _rss_after(cycle, 10_000)
        after = _rss_after(cycle, 100_000)
        assert after - baseline < 8 * 2**20, f"{cycle.__name__}: RSS grew by {(after - baseline) / 2**20:.1f} MB"
    fmu.freeFMUstate(reused)


INVALID_PARAMETERS = [
    ("mass", -1.0, "mass > 0"),
    ("mass", 0.0, "mass > 0"),
    ("damping", -0.5, "damping >= 0"),
    ("stiffness", float("nan"), "stiffness >= 0"),
    ("alpha", 0.25, "alpha <= 0"),
    ("alpha", -0.5, "alpha >= -0.333333"),
    ("max_step", 0.0, "max_step > 0"),
    ("newton_tol", -1e-3, "newton_tol > 0"),
    ("newton_max_iter", 0, "newton_max_iter >= 1"),
    ("force_interpolation", "cubic", "'linear', 'hold'"),
]


@pytest.mark.parametrize("name,value,allowed", INVALID_PARAMETERS, ids=[f"{n}={v}" for n, v, _ in INVALID_PARAMETERS])
def test_invalid_parameter_gives_fmi2error_naming_it(structure, name, value, allowed):
    structure.fmu.setupExperiment(startTime=0.0)
    structure.set(**{name: value})
    structure.fmu.enterInitializationMode()
    assert call_status(structure.fmu.exitInitializationMode) == FMI2_ERROR
    [message] = structure.errors()
    assert f"parameter {name} = {value!r}" in message and "allowed values are" in message and allowed in message


def test_non_finite_force_gives_fmi2error_and_leaves_the_state(structure):
    initialized(structure, PISTON)
    fmu_outputs(structure, 2)
    before = structure.real(*OUTPUTS)
    structure.set(force=float("inf"))
    assert call_status(structure.fmu.doStep, 2 * H, H) == FMI2_ERROR
    assert "input force = inf is not allowed" in structure.errors()[0]
    assert structure.real(*OUTPUTS) == before
    structure.set(force=1.0)
    structure.fmu.doStep(2 * H, H)  # the instance is still usable


def test_step_from_the_wrong_time_gives_fmi2error(structure):
    initialized(structure, PISTON)
    assert call_status(structure.fmu.doStep, 5 * H, H) == FMI2_ERROR
    assert "currentCommunicationPoint = 0.0005 is not allowed: the FMU is at t = 0.0" in structure.errors()[0]
    assert call_status(structure.fmu.doStep, 0.0, -H) == FMI2_ERROR


def test_newton_failure_discards_the_step_and_keeps_the_state(structure):
    initialized(structure, dict(HARDENING, stiffness_cubic=1e16, newton_max_iter=1, max_step=H))
    structure.set(force=1e6)
    assert call_status(structure.fmu.doStep, 0.0, H) == FMI2_DISCARD
    assert any("Newton" in text for status, _, text in structure.messages if status == 1)
    assert structure.real("displacement")[0] == HARDENING["x0"]


def test_an_unexpected_exception_is_fmi2fatal_and_leaves_the_process_intact(unzipped, structure):
    """pythonfmu 0.7 double-releases the instance when an exception reaches it; the adapters log
    instead, so even a nonsensical call (another FMU's state) ends in a clean fmi2Fatal."""
    from fmu_test_support import FMI2_FATAL

    fluid = open_slave(unzipped["fsi_fluid"], "fsi_fluid")
    fluid.initialize(config=json.dumps(dict(json.loads(SEED_FLUID_CONFIG), n_particles=20)))
    foreign_state = fluid.fmu.getFMUstate()
    initialized(structure, PISTON)
    assert call_status(structure.fmu.setFMUstate, foreign_state) == FMI2_FATAL
    assert any(status == FMI2_FATAL and "Traceback" in text for status, _, text in structure.messages), (
        structure.messages
    )
    fluid.fmu.freeFMUstate(foreign_state)
    fluid.free()
    for _ in range(3):  # instances keep working after the fatal one is freed
        other = open_slave(unzipped["fsi_structure"], "fsi_structure")
        initialized(other, PISTON)
        fmu_outputs(other, 2)
        other.free()


def test_the_alpha_range_is_the_steppers():
    """The FMU's table declares the HHT-α range the stepper accepts (the table is read without
    importing the solver, so the bound is written in both places and held equal here)."""
    from structure.hht import ALPHA_MAX, ALPHA_MIN

    alpha = next(v for v in STRUCTURE.variables if v.name == "alpha")
    assert (alpha.minimum, alpha.maximum) == (ALPHA_MIN, ALPHA_MAX)
