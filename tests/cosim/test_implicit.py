"""The implicit strategy against an exact solution, with stand-in FMUs that cost microseconds.

The stand-ins of ``test_master_exact.py``: an acoustic gas p = p0 + Z v and an exactly integrated
oscillator. A piston of mass m in front of that gas is the oscillator
m q'' + (c + A Z) q' + k q = -A (p0 - p_amb), whose added-mass ratio is Z A H / m. With m = 1e-5 kg
and H = 2e-5 s it is 8: explicit staggering is unstable there, and so is the plain fixed-point
iteration inside a step; Aitken's relaxation and IQN-ILS converge (van Brummelen 2009; Degroote
et al. 2009). The spring (k = 1e4 N/m) makes the slow time (c + A Z) / k = 0.4 ms = 20 H: resolved,
so the converged coupling's own error shows its order; the fast time m / (c + A Z) = 2.5 us is
below H, which only an implicit coupling survives.
"""

import math

import h5py
import numpy as np
import pytest
from cosim_testing import seed

from cosim.acceleration import ACCELERATIONS
from cosim.errors import CapabilityError, CosimError, DivergenceError, ScenarioError
from cosim.master import run
from cosim.results import read_results

C, K, A, Z, P0, P_AMB = 0.01, 1.0e4, 0.01, 400.0, 2.0e5, 1.0e5
LIGHT = 1.0e-5  # kg: Z A H / m = 8 at H = 2e-5 s
END = 2.0e-3

#: does a step's fixed point converge at Z A H / m = 8 with the accelerator's default options?
#: plain iteration: |dG/dF| > 1 (van Brummelen); constant omega = 0.5: |1 + omega (dG/dF - 1)| > 1;
#: Aitken and IQN-ILS are the secant method on this scalar fixed point. A new accelerator must say.
CONVERGES_AT_RATIO_8 = {"none": False, "constant": False, "aitken": True, "iqn-ils": True}


def exact_displacement(t, mass):
    """m q'' + (c + A Z) q' + k q = -A (p0 - p_amb), q(0) = q'(0) = 0 (over- or underdamped)."""
    r1, r2 = np.roots([mass, C + A * Z, K]).astype(complex)
    q_static = -A * (P0 - P_AMB) / K
    t = np.asarray(t, dtype=complex)
    q = q_static * (1.0 + (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r1 - r2))
    return q.real


def monolithic_displacement(mass, H, steps):
    """The same time discretisation solved as one system: per step, the force at t_{n+1} that the gas
    returns for the velocity the oscillator reaches under it (load linear in t, the stand-ins'
    contract), found exactly; what a converged implicit coupling must reproduce."""
    from scipy.linalg import expm

    a = np.zeros((4, 4))
    a[0, 1], a[1], a[2, 3] = 1.0, [-K / mass, -C / mass, 1.0 / mass, 0.0], 1.0
    P = expm(a * H)
    q, v, f0 = 0.0, 0.0, -A * (P0 - P_AMB)
    out = [q]
    for _ in range(steps):
        free = P[:2] @ np.array([q, v, f0, -f0 / H])  # the response to F1 = 0
        slope = P[1, 3] / H  # dv1/dF1
        f1 = (-A * (P0 - P_AMB) - A * Z * free[1]) / (1.0 + A * Z * slope)
        q, v = free + P[:2, 3] * f1 / H
        f0 = f1
        out.append(q)
    return np.array(out)


def scenario(standins, *overrides, structure="oscillator", mass=LIGHT):
    return seed(
        f"end_time={END}",
        f"structure.fmu={standins[structure]}",
        "structure.input_hold=linear",
        "structure.variables={force: force, displacement: displacement, velocity: velocity, "
        "acceleration: acceleration}",
        f"structure.parameters={{mass: {mass}, damping: {C}, stiffness: {K}}}",
        "output.snapshot_times=[]",
        "coupling.strategy=implicit",
        "coupling.step=2e-5",
        *overrides,
    )


def standin_run(standins, tmp_path, *overrides, mass=LIGHT, name="run.h5", **kwargs):
    out = tmp_path / name
    summary = run(
        scenario(standins, *overrides, mass=mass),
        out,
        overwrite=True,
        progress=False,
        fluid_fmu=standins["gas"],
        extra_parameters={"fluid": {"p0": P0, "impedance": Z}},
        **kwargs,
    )
    return summary, read_results(out)


@pytest.mark.parametrize("name", list(ACCELERATIONS))
def test_every_accelerator_converges_where_the_theory_says(standins, tmp_path, name):
    expected = CONVERGES_AT_RATIO_8[name]
    overrides = (f"coupling.acceleration.name={name}", "coupling.max_iterations=40")
    if expected:
        summary, res = standin_run(standins, tmp_path, *overrides)
        assert summary.complete and np.all(res["strategy/converged"] == 1.0)
        q = res["interface/displacement"]
        reference = monolithic_displacement(LIGHT, 2e-5, q.size - 1)
        assert np.max(np.abs(q - reference)) < 1e-7 * np.max(np.abs(reference))  # rtol 1e-8 per step
        assert res["strategy/iterations"].max() <= 12
    else:
        with pytest.raises(CosimError, match=r"did not converge in 40 iterations in step 1 \(to t = 2e-05 s\)"):
            standin_run(standins, tmp_path, *overrides)


@pytest.mark.slow
def test_converged_coupling_is_second_order_and_creates_no_energy(standins, tmp_path):
    """With the fast time m / (c + A Z) = 0.1 ms = 5 H resolved (m = 4e-4 kg, Z A H / m = 0.2)."""
    errors, mass = [], 4e-4
    for H in (4e-5, 2e-5, 1e-5):
        summary, res = standin_run(standins, tmp_path, f"coupling.step={H}", "coupling.rtol=1e-12", mass=mass)
        errors.append(np.max(np.abs(res["interface/displacement"] - exact_displacement(res["interface/time"], mass))))
        assert abs(summary.interface_energy_J) < 1e-9 * abs(summary.fluid_work_J)
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(observed - 2.0) < 0.2), (errors, observed)


def test_one_saved_state_per_fmu_per_step_freed_and_restored_before_each_evaluation(standins, tmp_path):
    summary, res = standin_run(standins, tmp_path, "coupling.acceleration.name=aitken")
    steps, evaluations = summary.steps_done, int(res["strategy/iterations"].sum())
    for side in ("fluid", "structure"):
        calls = summary.fmu_calls[side]
        assert calls["fmi2GetFMUstate"] == calls["fmi2FreeFMUstate"] == steps
        assert calls["fmi2SetFMUstate"] == evaluations
    # the fluid advances once more per step than the structure: the prediction
    assert summary.fmu_calls["fluid"]["fmi2DoStep"] == evaluations + steps
    assert summary.fmu_calls["structure"]["fmi2DoStep"] == evaluations


def test_residual_history_and_summary_agree_with_the_tolerances(standins, tmp_path):
    summary, res = standin_run(
        standins, tmp_path, "coupling.tolerances.force.rtol=1e-9", "coupling.tolerances.displacement.atol=1e-13"
    )
    iterations = res["strategy/iterations"]
    history_step = res["strategy/history/step"]
    assert history_step.size == iterations.sum()
    assert np.array_equal(np.bincount(history_step.astype(int))[1:], iterations.astype(int))
    last = np.r_[np.flatnonzero(np.diff(history_step)), history_step.size - 1]
    q, F = np.abs(res["interface/displacement"][1:]), np.abs(res["interface/force"][1:])
    assert np.all(res["strategy/history/residual_force"][last] <= 1e-9 * F * 1.0000001 + 1e-9)
    assert np.all(res["strategy/history/residual_displacement"][last] <= 1e-8 * q * 1.0000001 + 1e-13)
    assert np.array_equal(res["strategy/residual_force"], res["strategy/history/residual_force"][last])
    report = summary.extras["strategy"]
    assert report["iterations_mean"] == pytest.approx(iterations.mean())
    assert report["iterations_max"] == iterations.max() and report["flagged_steps"] == 0
    assert report["tolerances"]["force"] == {"atol": 1e-9, "rtol": 1e-9}
    assert report["acceleration"]["name"] == "iqn-ils"


def test_accept_policy_flags_unconverged_steps_and_error_policy_names_step_time_residuals(standins, tmp_path):
    tight = ("coupling.max_iterations=2", "coupling.rtol=1e-14", "coupling.acceleration.name=constant")
    heavy = 1e-3  # Z A H / m = 0.08: two relaxed iterations are close, not converged to 1e-14
    summary, res = standin_run(standins, tmp_path, *tight, "coupling.on_max_iterations=accept", mass=heavy)
    flagged = np.count_nonzero(res["strategy/converged"] == 0.0)
    assert summary.complete and flagged > 0
    assert summary.extras["strategy"]["flagged_steps"] == flagged
    assert summary.extras["strategy"]["flagged_times"][0] == pytest.approx(
        res["strategy/time"][np.argmax(res["strategy/converged"] == 0.0)]
    )
    assert "step(s) accepted unconverged" in summary.text()
    with pytest.raises(CosimError) as info:
        standin_run(standins, tmp_path, *tight, name="error.h5", mass=heavy)
    text = str(info.value)
    assert "did not converge in 2 iterations in step 1 (to t = 2e-05 s)" in text
    for quantity in ("displacement", "velocity", "force"):
        assert f"{quantity} " in text and f"x |{quantity}|" in text
    assert "coupling.on_max_iterations: accept" in text
    with h5py.File(tmp_path / "error.h5", "r") as f:
        assert not f.attrs["complete"] and "did not converge" in f.attrs["reason"]


def test_reuse_of_earlier_steps_saves_iterations(standins, tmp_path):
    _, plain = standin_run(standins, tmp_path, "coupling.acceleration={name: iqn-ils, reuse: 0}", name="a.h5")
    _, reused = standin_run(standins, tmp_path, "coupling.acceleration={name: iqn-ils, reuse: 2}", name="b.h5")
    # with reuse the first update is a quasi-Newton step from earlier steps' secants: the force is
    # right at the second evaluation and the third confirms the displacement; without, four
    assert reused["strategy/iterations"].min() == 3 and plain["strategy/iterations"].min() == 4
    assert reused["strategy/iterations"].mean() < plain["strategy/iterations"].mean()
    assert np.max(np.abs(reused["interface/displacement"] - plain["interface/displacement"])) < 1e-9


def test_explicit_staggering_at_the_same_ratio_is_stopped_naming_the_added_mass(standins, tmp_path):
    with pytest.raises(DivergenceError) as info:
        standin_run(standins, tmp_path, "coupling.strategy=serial_staggered", "coupling.predictor=second_order")
    text = str(info.value)
    assert "coupling instability at t = " in text and "coupling.guard.max_interface_energy" in text
    ratio = 1.0 * math.sqrt(1.4 * 1e5 / 1.0) * A * 2e-5 / LIGHT  # the scenario's gas next to the piston
    assert f"rho c A H / m = {ratio:.3g}" in text
    assert "coupling.strategy: implicit" in text and "smaller coupling.step" in text
    with h5py.File(tmp_path / "run.h5", "r") as f:
        assert not f.attrs["complete"] and "coupling instability" in f.attrs["reason"]
        for group in ("interface", "energy"):
            for name, data in f[group].items():
                if isinstance(data, h5py.Dataset):
                    assert np.all(np.isfinite(data[()])), f"{group}/{name}"


@pytest.mark.parametrize(
    "override,fragments",
    [
        (
            "coupling.acceleration.name=aitkin",
            ["coupling.acceleration.name: 'aitkin' is not allowed", "did you mean 'aitken'?"],
        ),
        (
            "coupling.acceleration={name: constant, omega: 1.5}",
            ["coupling.acceleration.omega: 1.5 is out of range", "allowed: a number > 0 and <= 1"],
        ),
        (
            "coupling.acceleration={name: aitken, reuse: 2}",
            ["coupling.acceleration.reuse: unknown key (value 2)", "allowed keys: name, initial_relaxation"],
        ),
        ("coupling.tolerances.force.atol=-1", ["coupling.tolerances.force.atol: -1.0 is out of range"]),
        ("coupling.max_iterations=0", ["coupling.max_iterations: 0 is out of range; allowed: an integer >= 1"]),
    ],
)
def test_bad_implicit_options_name_key_value_and_what_is_allowed(standins, override, fragments):
    with pytest.raises(ScenarioError) as info:
        scenario(standins, override)
    text = str(info.value)
    for fragment in fragments:
        assert fragment in text


def test_fmu_without_state_saving_stops_before_the_first_step(project_fmus, tmp_path):
    out = tmp_path / "never.h5"
    c_map = (
        "structure.variables={force: F, displacement: s, velocity: v, acceleration: a}",
        "structure.parameters={m: 0.5, d: 0.01, k: 1.0e5}",
        "structure.input_hold=constant",
    )
    with pytest.raises(CapabilityError) as info:
        run(
            seed(
                "end_time=1e-4",
                "fluid.n_particles=50",
                "output.snapshot_times=[]",
                "coupling.strategy=implicit",
                "coupling.acceleration.name=aitken",
                f"structure.fmu={project_fmus['c_structure']}",
                *c_map,
            ),
            out,
            progress=False,
        )
    text = str(info.value)
    assert "strategy 'implicit' needs canGetAndSetFMUstate=\"true\" but the structure FMU 'c_structure'" in text
    assert "strategies these FMUs support: serial_staggered, subcycled, parallel" in text
    assert not out.exists()
