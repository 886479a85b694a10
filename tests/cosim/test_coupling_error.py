"""The coupling error estimate of every strategy against the exact coupled solution.

The stand-in gas (p = p0 + Z v) and the exact oscillator make every error of the run the
coupling's, and the exact solution of the monolithic problem is known
(:mod:`test_master_exact`): the estimate can be compared with the true coupling error directly.
The scene's gas next to the piston is given the stand-in's impedance, rho c = 400 kg/(m2 s).
"""

from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from test_master_exact import END, P0, P_AMB, Z, exact_displacement, standin_run, standin_scenario

from cosim.coupling_error import CouplingErrorEstimator, ErrorModel
from cosim.plan import build_plan
from cosim.strategies import COUPLED, STRATEGIES
from cosim.strategies.staggered import chord_bias

GAS = f"fluid.regions=[{{x_start: 0.0, x_end: 1.0, rho: {Z**2 / (1.4 * P0)!r}, u: 0.0, p: {P0!r}}}]"
KNOWN = "structure.parameter_names={mass: mass, stiffness: stiffness, damping: damping}"
#: one small case per strategy: its options besides the strategy's name
OPTIONS = {
    "serial_staggered": ("coupling.predictor=first_order",),
    "parallel": ("coupling.predictor=second_order",),
    "subcycled": ("coupling.predictor=second_order", "coupling.fluid_substeps=3", "coupling.structure_substeps=2"),
    "implicit": ("coupling.predictor=none",),
}


def test_every_coupled_strategy_has_a_case():
    assert set(OPTIONS) == set(COUPLED)


@pytest.mark.parametrize("gas", ["gas", "gas_endpoints"])
@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_estimate_is_within_a_factor_3_of_the_true_coupling_error(standins, tmp_path, name, gas):
    """With the fluid's mean pressure (the impulses) and without it (the curvature term)."""
    if name not in COUPLED:
        assert STRATEGIES[name]().interface_defect(None) is None
        return
    summary, res = standin_run(
        standins, tmp_path, f"coupling.strategy={name}", "coupling.step=2e-5", GAS, KNOWN, *OPTIONS[name], gas=gas
    )
    t = res["interface/time"]
    true_error = res["interface/displacement"] - exact_displacement(t)
    estimate = summary.extras["coupling_error"]
    ratio = estimate["max_displacement_m"] / np.max(np.abs(true_error))
    assert 1 / 3 <= ratio <= 3, (name, estimate, np.max(np.abs(true_error)))
    # per step, too: the estimated error history follows the true one
    history = res["coupling_error/displacement"]
    assert history.shape == t.shape
    assert np.max(np.abs(history - true_error)) <= 0.25 * np.max(np.abs(true_error))


#: a pressure jump 30 % into the coupling step from 3 ms to 3.02 ms: a shock reaching the piston
JUMP_PRESSURE, JUMP_TIME = 1.0e5, 3.006e-3


@pytest.mark.parametrize("name", ["serial_staggered", "implicit"])
def test_the_impulse_of_a_force_jumping_inside_a_step_is_estimated(standins, tmp_path, name):
    """The gas's pressure jumps inside a step: the structure, given the force ramped from the
    step's start, gets the impulse ``h J (theta - 1/2)`` wrong whatever the strategy. With the
    fluid's mean pressure the estimate has it, sign and size; without it, it does not."""
    jump = {"jump_pressure": JUMP_PRESSURE, "jump_time": JUMP_TIME}
    ratios = {}
    for gas in ("gas", "gas_endpoints"):
        summary, res = standin_run(
            standins,
            tmp_path,
            f"coupling.strategy={name}",
            "coupling.predictor=second_order",
            "coupling.step=2e-5",
            GAS,
            KNOWN,
            gas=gas,
            fluid_parameters=jump,
            name=f"{gas}.h5",
        )
        t = res["interface/time"]
        after = np.where(t >= JUMP_TIME, exact_displacement(np.maximum(t - JUMP_TIME, 0.0)), 0.0)
        true_error = res["interface/displacement"] - exact_displacement(t) - JUMP_PRESSURE / (P0 - P_AMB) * after
        history = res["coupling_error/displacement"]
        ratios[gas] = summary.extras["coupling_error"]["max_displacement_m"] / np.max(np.abs(true_error))
        if gas == "gas":
            assert np.max(np.abs(history - true_error)) <= 0.05 * np.max(np.abs(true_error))
    print(name, ratios)
    assert 0.95 <= ratios["gas"] <= 1.05, ratios
    assert ratios["gas_endpoints"] < 0.1, ratios


@pytest.mark.parametrize("gas", ["gas", "gas_endpoints"])
def test_the_plan_maps_the_mean_pressure_where_the_fluid_has_it_and_says_so_where_not(standins, gas):
    plan = build_plan(standin_scenario(standins, GAS, KNOWN), fluid_fmu=standins[gas])
    notes = [note for note in plan.notes if "'mean_wall_pressure'" in note]
    density = [note for note in plan.notes if "'wall_density'" in note]
    try:
        # the stand-ins report no wall density: the impedance along the isentrope
        assert len(density) == 1 and "along the isentrope" in density[0], plan.notes
        if gas == "gas":
            assert plan.fluid.outputs == ["wall_pressure", "mean_wall_pressure"] and not notes
        else:
            assert plan.fluid.outputs == ["wall_pressure"]
            assert len(notes) == 1 and "does not see a force that jumps inside a step" in notes[0], plan.notes
    finally:
        plan.close()


def test_results_file_holds_the_series_and_the_totals(standins, tmp_path):
    summary, res = standin_run(standins, tmp_path, "coupling.step=2e-5", GAS, KNOWN)
    with h5py.File(tmp_path / "run.h5", "r") as f:
        group = f["coupling_error"]
        assert {"time", "force_defect", "displacement", "force"} <= set(group)
        assert group["displacement"].attrs["units"] == "m" and group["force"].attrs["units"] == "N"
        assert group.attrs["max_displacement_m"] == pytest.approx(np.max(np.abs(group["displacement"][()])))
        assert group.attrs["max_force_N"] == pytest.approx(np.max(np.abs(group["force"][()])))
        assert group["time"][-1] == pytest.approx(END)
    assert "coupling error estimated: displacement" in summary.text()


def test_without_the_structure_model_the_summary_says_which_keys(standins, tmp_path):
    summary, res = standin_run(standins, tmp_path, "coupling.step=2e-5", GAS)
    why = summary.extras["coupling_error"]["not_available"]
    assert "structure.parameter_names.stiffness" in why and "structure.parameter_names.damping" in why
    assert "coupling error not estimated" in summary.text()
    assert "coupling_error/displacement" not in res


def test_chord_bias_of_the_sub_cycled_exchange():
    """By hand for f = t^2/2: one ramp, 1/12; fluid samples at thirds, structure ramps at halves,
    1/48 + 1/144 = 1/36 (the middle node interpolated between the samples at 1/3 and 2/3)."""
    assert chord_bias(1, 1) == pytest.approx(1 / 12, rel=1e-6)
    assert chord_bias(3, 2) == pytest.approx(1 / 36, rel=1e-5)
    assert chord_bias(2, 2) == pytest.approx(1 / 48, rel=1e-5)


class _Stub:
    """The attributes of a CoupledSystem the estimator reads, with a constant force defect."""

    linear_hold, p, p_end, F, F_end, q, v, v_end = True, 1e5, 1e5, 0.0, 0.0, 0.0, 0.0, 0.0
    fluid_mean = fluid_density = False  # no impulses (the curvature term), no wall density (the isentrope)

    def __init__(self, H):
        self.H = H
        self.grid = SimpleNamespace(t_start=0.0, t_end=1.0)

    def force(self, p):
        return 0.0

    def time(self, n):
        return n * self.H

    def step(self, n):
        return self.H


def test_error_equation_against_the_exact_step_response():
    """A constant force defect D on m e'' + c e' + k e = D: e -> D/k, overshoot as the exact solution."""
    m, c, k, D, H = 0.5, 2.0, 1.0e5, 1.0, 1e-5
    model = ErrorModel(m, c, k, 0.0, 0.0, 1.4, 1.0, 1e5, 0.0)  # coupling factor 0: no gas impedance
    system = _Stub(H)
    estimator = CouplingErrorEstimator(model, system)
    estimator._defect_start = D
    rows = [estimator.step(system, n, 0.0, D) for n in range(3000)]
    t = np.array([r[0] for r in rows])
    e = np.array([r[2] for r in rows])
    w0, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd = w0 * np.sqrt(1 - zeta**2)
    exact = D / k * (1 - np.exp(-zeta * w0 * t) * (np.cos(wd * t) + zeta * w0 / wd * np.sin(wd * t)))
    assert np.max(np.abs(e - exact)) < 1e-3 * D / k


def test_impedance_from_the_wall_density_or_along_the_isentrope():
    """rho c A with the density the fluid reports; without it, the density along the isentrope
    from the initial gas (rho_0 (p / p_0)^(1/gamma)), which behind a shock is too large."""
    model = ErrorModel(0.5, 0.0, 1.0e5, 0.0, 0.0, 1.4, 1.0, 1.0e5, 0.01)
    assert model.impedance(1.0e5) == pytest.approx(-0.01 * np.sqrt(1.4 * 1.0e5 * 1.0))
    p = 3.0e5
    assert model.impedance(p) == pytest.approx(-0.01 * np.sqrt(1.4 * p * 3.0 ** (1 / 1.4)))
    assert model.impedance(p, 2.0) == pytest.approx(-0.01 * np.sqrt(1.4 * p * 2.0))
