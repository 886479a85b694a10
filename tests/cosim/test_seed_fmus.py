"""The seed case through the project's real FMUs (SPH fluid, HHT structure, the C structure).

Runs are kept short (the shock reaches the piston at ~0.83 ms; 2 ms shows the piston's answer)
and use 200 particles where the assertion is about coupling, not about the gas resolution.
"""

import numpy as np
import pytest
from cosim_testing import rigid, seed

from cosim.errors import CapabilityError
from cosim.master import run
from cosim.plots import exact_reference
from cosim.results import read_results

SHORT = ("end_time=2.0e-3", "fluid.n_particles=200", "output.snapshot_times=[]")
C_MAP = (
    "structure.variables={force: F, displacement: s, velocity: v, acceleration: a}",
    "structure.parameters={m: 0.5, d: 0.01, k: 1.0e5, h_max: 1.0e-6}",
)


def history(tmp_path, name, *overrides):
    out = tmp_path / f"{name}.h5"
    summary = run(seed(*SHORT, *overrides), out, progress=False)
    assert summary.complete, summary.reason
    res = read_results(out)
    return res["interface/time"], res["interface/displacement"], summary


@pytest.mark.slow
@pytest.mark.parametrize(
    "substeps,steps",
    [
        (("coupling.structure_substeps=4",), (4e-5, 2e-5, 1e-5)),
        (("coupling.fluid_substeps=2", "coupling.structure_substeps=2"), (8e-5, 4e-5, 2e-5)),
    ],
)
def test_explicit_and_subcycled_converge_to_each_other(project_fmus, tmp_path, substeps, steps):
    """The gap between CSS (no predictor, first order) and sub-cycled runs shrinks with H, at least
    at first order (faster at the larger H of the second case, where O(H^2) terms still count).

    With fluid sub-steps the fluid lands on other communication points, so its own CFL time error
    differs between the two runs by an amount that does not shrink with H: those runs are compared
    at larger H, where the coupling error dominates.
    """
    diffs = []
    for H in steps:
        t1, q1, _ = history(tmp_path, f"css{H}", f"coupling.step={H}", "coupling.predictor=none")
        t2, q2, _ = history(
            tmp_path,
            f"sub{H}",
            f"coupling.step={H}",
            "coupling.strategy=subcycled",
            "coupling.predictor=second_order",
            *substeps,
        )
        assert np.array_equal(t1, t2)
        diffs.append(np.max(np.abs(q1 - q2)))
    amplitude = np.max(np.abs(q2))
    assert amplitude > 1e-3  # the piston has really moved
    orders = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    assert np.all(orders > 0.7), (diffs, orders)
    assert diffs[-1] < 0.01 * amplitude


@pytest.mark.slow
def test_c_structure_fmu_gives_the_same_piston_history(project_fmus, tmp_path):
    """The C FMU (RK4, h_max = 1e-6: integration error negligible) against the builtin HHT FMU,
    which ramps its force linearly over each step.

    Held (input_hold constant, the FMI default): the load lags by H/2 on average, so the histories
    differ by about a time shift of H/2, |dq| <~ (H/2) max|v|. We allow H max|v| (twice that) and
    check that the gap halves with H: it is the input hold's, first order.

    Ramped (the default: the FMU declares canInterpolateInputs, so the master sets the force at the
    step's start and its derivative, fmi2SetRealInputDerivatives): both FMUs see the same load and
    the gap falls to the integrators' difference, under 2 % of the held gap.
    """
    c_fmu = project_fmus["c_structure"]
    held, ramped, bounds = [], [], []
    for H in (2e-5, 1e-5):
        steps = round(2e-3 / H)
        _, q_b, summary_b = history(tmp_path, f"lin{H}", f"coupling.step={H}")
        res = read_results(tmp_path / f"lin{H}.h5")
        _, q_c, summary_c = history(
            tmp_path, f"c{H}", f"coupling.step={H}", f"structure.fmu={c_fmu}", *C_MAP, "structure.input_hold=constant"
        )
        assert summary_c.fmu_calls["structure"]["fmi2DoStep"] == steps
        assert "fmi2SetRealInputDerivatives" not in summary_c.fmu_calls["structure"]
        _, q_r, summary_r = history(tmp_path, f"r{H}", f"coupling.step={H}", f"structure.fmu={c_fmu}", *C_MAP)
        assert summary_r.fmu_calls["structure"]["fmi2SetRealInputDerivatives"] == steps
        held.append(np.max(np.abs(q_b - q_c)))
        ramped.append(np.max(np.abs(q_b - q_r)))
        bounds.append(H * np.max(np.abs(res["interface/velocity"])))
    assert np.max(np.abs(q_b)) > 1e-3
    assert all(g < b for g, b in zip(held, bounds)), (held, bounds)
    assert 1.5 < held[0] / held[1] < 2.6, held
    assert all(r < 0.02 * g for r, g in zip(ramped, held)), (ramped, held)


def test_state_saving_strategy_with_the_c_fmu_stops_before_the_run(project_fmus, tmp_path):
    out = tmp_path / "never.h5"
    with pytest.raises(CapabilityError) as info:
        run(
            seed(*SHORT, "coupling.strategy=implicit", f"structure.fmu={project_fmus['c_structure']}", *C_MAP),
            out,
            progress=False,
        )
    assert "strategy 'implicit' needs canGetAndSetFMUstate=\"true\" but the structure FMU 'c_structure'" in str(
        info.value
    )
    assert "serial_staggered" in str(info.value)
    assert not out.exists()


def test_rigid_tube_loads_no_structure_and_matches_the_exact_solution(project_fmus, tmp_path):
    """500 particles at the paper's 0.743 ms, before any wave reaches a wall.

    Bound: L1(rho) <= 1 % of the density jump (9 kg/m3), i.e. 0.09 kg/m3; PySPH's Sod
    runs reach ~0.5 % of their jump at 400 particles, so this is twice a peer's error.
    """
    scenario = rigid()
    out = tmp_path / "rigid.h5"
    summary = run(scenario, out, progress=False)
    assert list(summary.fmu_calls) == ["fluid"]
    res = read_results(out)
    assert res["fluid/time"][0] == pytest.approx(0.743e-3, rel=1e-12)
    reference = exact_reference(scenario.data)  # as the plots read it from a results file
    solution, x0, t_valid = reference.solution, reference.x0, reference.t_valid
    assert 0.743e-3 < t_valid
    x = res["fluid/x"][0]
    exact = solution.sample(x, 0.743e-3, x0=x0)
    assert np.mean(np.abs(res["fluid/rho"][0] - exact.rho)) <= 0.01 * 9.0
