"""The master against an exact solution, with stand-in FMUs that cost microseconds.

A piston on a mass-spring-damper in front of a semi-infinite acoustic gas, p = p0 + Z v, coupled
by force = -A (p - p_ambient), is the damped oscillator m q'' + (c + A Z) q' + k q = -A (p0 - p_amb).
The structure stand-in integrates exactly for a load linear in time, so every error measured here
is the coupling scheme's: its order in H, and the interface energy it creates.
"""

import math

import h5py
import numpy as np
import pytest
from cosim_testing import seed

from cosim.errors import CapabilityError, DivergenceError, FMUCallError, ResultsFileExists
from cosim.master import run
from cosim.results import read_results

M, C, K, A, Z, P0, P_AMB = 0.5, 0.01, 1.0e5, 0.01, 400.0, 2.0e5, 1.0e5
END = 0.01


def exact_displacement(t):
    c = C + A * Z
    w0 = math.sqrt(K / M)
    zeta = c / (2.0 * math.sqrt(K * M))
    wd = w0 * math.sqrt(1.0 - zeta**2)
    q_static = -A * (P0 - P_AMB) / K
    return q_static * (1.0 - np.exp(-zeta * w0 * t) * (np.cos(wd * t) + zeta * w0 / wd * np.sin(wd * t)))


def standin_scenario(standins, *overrides, structure="oscillator"):
    """The seed scenario with the exact oscillator as a foreign structure FMU (linear force hold)."""
    return seed(
        f"end_time={END}",
        f"structure.fmu={standins[structure]}",
        "structure.input_hold=linear",
        "structure.variables={force: force, displacement: displacement, velocity: velocity, "
        "acceleration: acceleration}",
        "structure.parameters={mass: 0.5, damping: 0.01, stiffness: 1.0e5}",
        "output.snapshot_times=[]",
        *overrides,
    )


def standin_run(
    standins, tmp_path, *overrides, structure="oscillator", name="run.h5", gas="gas", fluid_parameters=None, **kwargs
):
    scenario = standin_scenario(standins, *overrides, structure=structure)
    out = tmp_path / name
    summary = run(
        scenario,
        out,
        overwrite=True,
        progress=False,
        fluid_fmu=standins[gas],
        extra_parameters={"fluid": {"p0": P0, "impedance": Z, **(fluid_parameters or {})}},
        **kwargs,
    )
    return summary, read_results(out)


def max_error(results):
    return float(np.max(np.abs(results["interface/displacement"] - exact_displacement(results["interface/time"]))))


# (strategy, predictor, extra overrides) -> expected order of the displacement error in H
ORDERS = [
    ("serial_staggered", "none", (), 1),
    ("serial_staggered", "first_order", (), 2),
    ("serial_staggered", "second_order", (), 2),
    ("parallel", "none", (), 1),
    ("parallel", "second_order", (), 1),  # the held force limits Jacobi to first order
    ("subcycled", "second_order", ("coupling.fluid_substeps=3", "coupling.structure_substeps=2"), 2),
    ("implicit", "none", (), 2),  # converged: only the linear load interpolation is left
]


@pytest.mark.slow
@pytest.mark.parametrize("strategy,predictor,extra,order", ORDERS)
def test_observed_order_against_exact_solution(standins, tmp_path, strategy, predictor, extra, order):
    errors = []
    for H in (4e-5, 2e-5, 1e-5):
        _, res = standin_run(
            standins,
            tmp_path,
            f"coupling.strategy={strategy}",
            f"coupling.predictor={predictor}",
            f"coupling.step={H}",
            *extra,
        )
        errors.append(max_error(res))
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(observed - order) < 0.15), (errors, observed)
    assert errors[-1] < 1e-4 * abs(exact_displacement(np.array([END]))[0]) * (100 if order == 1 else 1)


def test_interface_energy_order_follows_the_predictor(standins, tmp_path):
    """Piperno & Farhat: O(H) interface energy without prediction, O(H^2)+ with a predictor."""

    def energy(predictor, H):
        summary, res = standin_run(standins, tmp_path, f"coupling.predictor={predictor}", f"coupling.step={H}")
        assert res["energy/interface_energy"][-1] == pytest.approx(summary.interface_energy_J)
        return abs(summary.interface_energy_J)

    none = [energy("none", H) for H in (2e-5, 1e-5)]
    first = [energy("first_order", H) for H in (2e-5, 1e-5)]
    assert math.log2(none[0] / none[1]) == pytest.approx(1.0, abs=0.1)
    assert math.log2(first[0] / first[1]) == pytest.approx(2.0, abs=0.1)
    assert first[1] < none[1] / 100


def test_implicit_closes_the_interface_energy_and_records_iterations(standins, tmp_path):
    summary, res = standin_run(
        standins, tmp_path, "coupling.strategy=implicit", "coupling.step=2e-5", "coupling.rtol=1e-12"
    )
    assert abs(summary.interface_energy_J) < 1e-9 * summary.fluid_work_J
    assert np.all(res["strategy/converged"] == 1.0)
    assert 2 <= res["strategy/iterations"].min() and res["strategy/iterations"].max() <= 10
    calls = summary.fmu_calls["fluid"]
    assert calls["fmi2GetFMUstate"] == calls["fmi2FreeFMUstate"] == summary.steps_done
    assert calls["fmi2SetFMUstate"] == calls["fmi2DoStep"] - summary.steps_done


def test_ticks_are_exact_and_results_are_documented(standins, tmp_path):
    summary, res = standin_run(standins, tmp_path, "coupling.step=1e-5")
    t = res["interface/time"]
    assert t.size == 1001 and np.array_equal(t, 0.0 + np.arange(1001) * 1e-5)
    attrs = res["attrs"]
    assert attrs["complete"] and attrs["reason"].startswith("finished")
    assert "coupling:" in attrs["scenario_yaml"] and attrs["strategy"] == "serial_staggered"
    for key in ("version_fsi_fmi", "version_fmpy", "version_numpy", "wall_time_s", "fmu_calls"):
        assert key in attrs
    assert res["interface/force"][-1] == pytest.approx(-A * (res["interface/pressure"][-1] - P_AMB))
    assert summary.fmu_calls["structure"]["fmi2DoStep"] == 1000


def test_refuses_to_overwrite(standins, tmp_path):
    out = tmp_path / "run.h5"
    out.write_bytes(b"precious")
    with pytest.raises(ResultsFileExists, match=r"--overwrite.*run-2\.h5"):
        run(standin_scenario(standins), out, progress=False, fluid_fmu=standins["gas"])
    assert out.read_bytes() == b"precious"


def test_ctrl_c_leaves_a_valid_file_flagged_incomplete(standins, tmp_path):
    def interrupt(n, system):
        if n >= 256:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        standin_run(standins, tmp_path, "coupling.step=1e-5", on_step=interrupt)
    with h5py.File(tmp_path / "run.h5", "r") as f:
        assert not f.attrs["complete"]
        assert f.attrs["reason"] == "interrupted (SIGINT) at t = 0.00256 s after 256 steps"
        assert f["interface/time"].shape == (257,)
        assert f["energy/interface_energy"].shape == (257,)


def test_fmu_error_mid_run_names_instance_call_time_and_log(standins, tmp_path):
    with pytest.raises(FMUCallError) as info:
        run(
            standin_scenario(standins),
            tmp_path / "run.h5",
            progress=False,
            fluid_fmu=standins["gas"],
            extra_parameters={"fluid": {"fail_at": 5e-3}},
        )
    text = str(info.value)
    assert "FMU 'fluid': fmi2DoStep returned fmi2Discard at t = 0.005 s" in text
    assert "forced failure at t = 0.005" in text
    with h5py.File(tmp_path / "run.h5", "r") as f:
        assert not f.attrs["complete"] and "fmi2DoStep returned fmi2Discard" in f.attrs["reason"]
        assert f["interface/time"][-1] == pytest.approx(5e-3)


def test_divergence_guard_stops_with_a_message(standins, tmp_path):
    with pytest.raises(DivergenceError, match=r"\|displacement\| = .* exceeds the guard 0.001 m"):
        standin_run(standins, tmp_path, "coupling.guard.max_displacement=1e-3")
    with h5py.File(tmp_path / "run.h5", "r") as f:
        assert not f.attrs["complete"] and "diverged" in f.attrs["reason"]


def test_state_saving_strategy_stops_before_the_run(standins, tmp_path):
    out = tmp_path / "never.h5"
    with pytest.raises(CapabilityError) as info:
        standin_run(standins, tmp_path, "coupling.strategy=implicit", structure="oscillator_nostate", name="never.h5")
    text = str(info.value)
    assert "strategy 'implicit' needs canGetAndSetFMUstate=\"true\" but the structure FMU 'exact_oscillator'" in text
    assert "strategies these FMUs support: serial_staggered, subcycled, parallel" in text
    assert not out.exists()


def test_unknown_parameter_and_variable_stop_before_the_run(standins, tmp_path):
    from cosim.errors import ScenarioError

    with pytest.raises(ScenarioError) as info:
        standin_run(
            standins, tmp_path, "structure.parameters={mass: 0.5, stifness: 3}", "structure.variables.velocity=vel"
        )
    problems = info.value.problems
    assert any(
        "structure.parameters.stifness: FMU 'exact_oscillator' has no parameter 'stifness'; did you mean "
        "'stiffness'?" in p
        for p in problems
    )
    assert (
        "structure.variables.velocity: FMU 'exact_oscillator' has no variable 'vel'; its outputs: "
        "displacement, velocity, acceleration" in problems
    )
