"""c_structure: the C FMU solves m s'' + d s' + k s + k3 s^3 = F to RK4 accuracy, with fmi2 semantics."""

from __future__ import annotations

import ctypes

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import fmi2FMUstate
from fmu_test_support import FMI2_ERROR, call_status, open_slave

M, D, K, F = 0.5, 0.01, 1.0e5, 100.0


def exact_step_response(t, s0=0.0):
    """Underdamped m s'' + d s' + k s = F, s(0) = s0, s'(0) = 0."""
    wn = np.sqrt(K / M)
    zeta = D / (2.0 * np.sqrt(K * M))
    wd = wn * np.sqrt(1.0 - zeta**2)
    s_static = F / K
    decay = np.exp(-zeta * wn * t)
    return s_static + (s0 - s_static) * decay * (np.cos(wd * t) + zeta / np.sqrt(1.0 - zeta**2) * np.sin(wd * t))


@pytest.fixture
def c_structure(unzipped):
    slave = open_slave(unzipped["c_structure"], "c_structure")
    yield slave
    slave.free()


def run(slave, h_max, steps=40, h=2.5e-4):
    slave.initialize(m=M, d=D, k=K, F=F, s0=0.0, h_max=h_max)
    s = []
    for n in range(steps):
        slave.fmu.doStep(n * h, h)
        s.append(slave.real("s")[0])
    return np.array(s), h * np.arange(1, steps + 1)


def test_matches_the_exact_solution_with_fourth_order_convergence(unzipped):
    errors = []
    for h_max in (2.5e-4, 1.25e-4, 6.25e-5):
        slave = open_slave(unzipped["c_structure"], "c_structure")
        s, t = run(slave, h_max)
        slave.free()
        errors.append(np.max(np.abs(s - exact_step_response(t))))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.8) & (orders < 4.2)), (errors, orders)
    # RK4 on an oscillator: phase error (w h)^5 / 120 per step, so the error after N steps of
    # amplitude A is about A N (w h)^5 / 120
    w, h, n_steps = np.sqrt(K / M), 6.25e-5, 0.01 / 6.25e-5
    predicted = (F / K) * n_steps * (w * h) ** 5 / 120.0
    assert 0.5 * predicted < errors[-1] < 2.0 * predicted, (errors[-1], predicted)


def test_runs_under_fmpy_simulate_fmu(built_fmus):
    result = fmpy.simulate_fmu(
        str(built_fmus["c_structure"]), stop_time=0.01, output_interval=1e-3, start_values={"F": F}
    )
    np.testing.assert_allclose(result["s"], exact_step_response(result["time"]), rtol=0, atol=1e-9 * F / K)


def test_initial_acceleration_from_equilibrium(c_structure):
    c_structure.initialize(m=M, d=D, k=K, k3=2e9, F=F, s0=1e-3, v0=0.5)
    [a] = c_structure.real("a")
    assert a == pytest.approx((F - D * 0.5 - K * 1e-3 - 2e9 * 1e-9) / M, rel=1e-14)


def test_state_saving_is_refused_as_declared(c_structure):
    c_structure.initialize()
    state = fmi2FMUstate()
    get_state = c_structure.fmu.fmi2GetFMUstate
    assert call_status(get_state, c_structure.fmu.component, ctypes.byref(state)) == FMI2_ERROR
    assert "fmi2GetFMUstate is not supported: canGetAndSetFMUstate is false" in c_structure.errors()[0]
    assert fmpy.read_model_description(c_structure.fmu.unzipDirectory).coSimulation.canGetAndSetFMUstate is False


@pytest.mark.parametrize(
    "name,value,allowed",
    [
        ("m", 0.0, "m > 0"),
        ("m", -2.0, "m > 0"),
        ("d", -1.0, "d >= 0"),
        ("k", float("nan"), "k >= 0"),
        ("h_max", 0.0, "h_max > 0"),
        ("s0", float("inf"), "finite"),
    ],
)
def test_invalid_parameter_gives_fmi2error_naming_it(c_structure, name, value, allowed):
    c_structure.fmu.setupExperiment(startTime=0.0)
    c_structure.set(**{name: value})
    c_structure.fmu.enterInitializationMode()
    assert call_status(c_structure.fmu.exitInitializationMode) == FMI2_ERROR
    [message] = c_structure.errors()
    assert f"parameter {name} = " in message and "allowed values are" in message and allowed in message


def test_input_and_time_checks(c_structure):
    c_structure.initialize()
    c_structure.set(F=float("nan"))
    assert call_status(c_structure.fmu.doStep, 0.0, 1e-4) == FMI2_ERROR
    assert "input F = nan is not allowed" in c_structure.errors()[-1]
    c_structure.set(F=1.0)
    c_structure.fmu.doStep(0.0, 1e-4)
    assert call_status(c_structure.fmu.doStep, 0.0, 1e-4) == FMI2_ERROR  # cannot go back
    assert "cannot go back" in c_structure.errors()[-1]
    assert call_status(lambda: c_structure.set(s=1.0)) == FMI2_ERROR
    assert "s is an output and cannot be set" in c_structure.errors()[-1]
    assert call_status(lambda: c_structure.set(m=1.0)) == FMI2_ERROR
    assert "parameter m has variability fixed" in c_structure.errors()[-1]


def test_variable_step_sizes_give_the_same_solution_as_fixed_ones(unzipped):
    a = open_slave(unzipped["c_structure"], "c_structure")
    b = open_slave(unzipped["c_structure"], "c_structure")
    for slave in (a, b):
        slave.initialize(m=M, d=D, k=K, F=F, h_max=1e-5)
    t = 0.0
    for h in (1e-4, 3e-4, 2e-4, 4e-4):
        a.fmu.doStep(t, h)
        t += h
    for n in range(10):
        b.fmu.doStep(n * 1e-4, 1e-4)
    assert a.real("s")[0] == pytest.approx(exact_step_response(1e-3), rel=1e-9)
    assert b.real("s")[0] == pytest.approx(exact_step_response(1e-3), rel=1e-9)
    a.free()
    b.free()


def test_guid_mismatch_refuses_to_instantiate(unzipped):
    from fmpy.fmi2 import FMU2Slave

    fmu = FMU2Slave(
        guid="{00000000-0000-0000-0000-000000000000}",
        unzipDirectory=unzipped["c_structure"],
        modelIdentifier="c_structure",
        instanceName="wrong",
    )
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate()
    fmu.freeLibrary()
