"""Observed orders, Pareto fronts, Richardson extrapolation and the error metrics, on cases with a
known answer (no simulation runs here)."""

import math

import numpy as np
import pytest
from study_testing import RIGID, SEED

from cosim.errors import ScenarioError
from cosim.scenario import load_scenario
from cosim.study import estimate_order, exact_reference_for, extrapolate, local_orders, observed_order, pareto_front
from cosim.study.metrics import common_time_grid, run_errors
from cosim.study.reference import TabulatedReference, richardson


@pytest.mark.parametrize("order", [1.0, 2.0, 0.5])
def test_observed_order_recovers_a_power_law(order):
    h = np.array([8e-5, 4e-5, 2e-5, 1e-5])
    fit = observed_order(h, 3.0 * h**order)
    assert fit.order == pytest.approx(order, abs=1e-12) and fit.points == 4
    assert fit.predict(1e-3) == pytest.approx(3.0 * 1e-3**order, rel=1e-9)
    assert local_orders(h, 3.0 * h**order) == pytest.approx([order] * 3, abs=1e-12)


def test_observed_order_is_a_least_squares_slope_and_skips_unusable_points():
    h = np.array([4.0, 2.0, 1.0, 0.5, 0.25])
    e = np.array([16.0, 4.0 * 1.1, 1.0, np.nan, 0.0])  # one noisy point, a failed run, an exact zero
    fit = observed_order(h, e)
    slope = np.polyfit(np.log(h[:3]), np.log(e[:3]), 1)[0]
    assert fit.points == 3 and fit.order == pytest.approx(slope, rel=1e-12)
    assert 1.9 < fit.order < 2.1
    assert math.isnan(observed_order([1.0, 1.0], [1.0, 2.0]).order)  # one resolution: no slope
    assert local_orders([1.0, 2.0, 4.0], [1.0, 2.0, 8.0]) == pytest.approx([2.0, 1.0])  # coarsest pair first
    with pytest.raises(ValueError, match=r"h has shape \(2,\) and e has shape \(3,\)"):
        observed_order([1.0, 2.0], [1.0, 2.0, 3.0])


def test_pareto_front_marks_the_non_dominated_points():
    cost = np.array([1.0, 2.0, 3.0, 2.0, 4.0, np.nan, 1.0])
    error = np.array([10.0, 5.0, 1.0, 6.0, 1.0, 0.1, 10.0])
    # 3 is dominated by 1 (same cost, lower error); 4 by 2 (equal error, lower cost); nan never counts;
    # 0 and 6 are equal: neither dominates the other
    assert pareto_front(cost, error).tolist() == [True, True, True, False, False, False, True]


def test_richardson_recovers_the_limit_of_a_synthetic_sequence():
    t = np.linspace(0.0, 1.0, 101)
    exact = np.sin(3.0 * t)
    f = {h: exact + 0.7 * h**2 * np.cos(5.0 * t) for h in (0.1, 0.05, 0.025)}
    assert np.max(np.abs(extrapolate(f[0.05], f[0.1], 2.0, 2.0) - exact)) < 1e-14
    # with a higher-order term left, the extrapolation is off by that term's share only
    g = {h: exact + 0.7 * h**2 * np.cos(5 * t) + 2.0 * h**3 for h in (0.1, 0.05, 0.025)}
    residual = np.max(np.abs(extrapolate(g[0.025], g[0.05], 2.0, 2.0) - exact))
    # b h^3 + (b h^3 - b (2h)^3) / 3 = -4/3 b h^3
    assert residual == pytest.approx(4.0 / 3.0 * 2.0 * 0.025**3, rel=1e-6)
    d21, d32 = (np.max(np.abs(f[0.05] - f[0.025])), np.max(np.abs(f[0.1] - f[0.05])))
    assert estimate_order([0.025, 0.05, 0.1], [d21, d32]) == pytest.approx(2.0, abs=1e-9)
    # unequal ratios: h = 1, 3, 4 with e = h^1.5
    e = {h: h**1.5 for h in (1.0, 3.0, 4.0)}
    assert estimate_order([1.0, 3.0, 4.0], [e[3.0] - e[1.0], e[4.0] - e[3.0]]) == pytest.approx(1.5, abs=1e-9)
    with pytest.raises(ValueError, match="ratio = 1.0: allowed: h_coarse / h_fine > 1"):
        extrapolate(f[0.05], f[0.1], 1.0, 2.0)
    with pytest.raises(ValueError, match="not in the asymptotic range"):
        estimate_order([1.0, 2.0, 4.0], [1.0, 1e-9])


def results_dict(t, q, snapshots=(), strategy="serial_staggered", energy=0.0, work=1.0):
    """A read_results-shaped dict: interface history, energy, and fluid snapshots (time, x, fields)."""
    data = {
        "attrs": {"strategy": strategy},
        "interface/time": np.asarray(t),
        "interface/displacement": np.asarray(q),
        "energy/interface_energy": np.array([0.0, energy]),
        "energy/fluid_work": np.array([0.0, work]),
    }
    if snapshots:
        data["fluid/time"] = np.array([s[0] for s in snapshots])
        for key in ("x", "rho", "u", "p"):
            data[f"fluid/{key}"] = np.array([s[1][key] for s in snapshots])
    return data


def test_run_errors_have_the_documented_definitions():
    t_run = np.arange(0, 101) * 1e-5  # the run's ticks, H = 1e-5
    t_grid = common_time_grid(0.0, 1e-3, 2e-5)  # H_max = 2e-5: every other tick
    assert t_grid.size == 51 and t_grid[-1] == pytest.approx(1e-3)
    q_ref = np.sin(2e3 * t_run)
    bump = np.where(np.arange(101) == 40, 3e-3, 0.0)  # at t = 4e-4, on the grid
    x = np.linspace(0.0, 1.0, 50)
    ref_fields = {"x": x, "rho": 1.0 + x, "u": 2.0 * x, "p": 1e5 + x}
    run_fields = dict(ref_fields, rho=ref_fields["rho"] + np.where(x < 0.2, 0.5, 0.0))
    reference = TabulatedReference(t_run, q_ref, {5e-4: (x, {k: ref_fields[k] for k in ("rho", "u", "p")})}, "ref")
    data = results_dict(t_run, q_ref + 1e-4 + bump, [(5e-4, run_fields)], energy=-2e-3, work=4.0)
    errors = run_errors(data, reference, t_grid)
    assert errors["piston_max_m"] == pytest.approx(1e-4 + 3e-3, rel=1e-12)
    rms = math.sqrt(((50 * 1e-4**2) + (1e-4 + 3e-3) ** 2) / 51)
    assert errors["piston_l2_m"] == pytest.approx(rms, rel=1e-12)
    assert errors["rho_l1@0.5ms"] == pytest.approx(0.5 * np.sum(x < 0.2) / x.size, rel=1e-12)
    assert errors["u_l1@0.5ms"] == 0.0 and errors["rho_l1"] == errors["rho_l1@0.5ms"]
    assert errors["interface_energy_error_J"] == 2e-3 and errors["interface_energy_rel"] == pytest.approx(5e-4)
    # a rigid tube has no piston history and no interface energy to compare
    rigid = run_errors(results_dict(t_run, np.zeros(101), strategy="fluid_only"), reference, t_grid)
    assert "piston_max_m" not in rigid and "interface_energy_error_J" not in rigid


def test_richardson_reference_of_runs_recovers_the_limit_of_histories_and_fields():
    t = np.arange(0, 101) * 1e-5
    x = np.linspace(0.0, 1.0, 40)
    limit_q, limit_rho = np.cos(1e3 * t), 1.0 + x**2

    def run(h):
        snap = (5e-4, {"x": x, "rho": limit_rho + 10.0 * h * x, "u": 0 * x + 1.0, "p": 1e5 + 0 * x + h})
        return results_dict(t, limit_q + 3e3 * h * np.sin(2e3 * t), [snap])

    runs = [(h, run(h)) for h in (1e-5, 2e-5, 4e-5)]
    reference, orders, skipped = richardson(runs, t, None, "R")
    assert orders["displacement"] == pytest.approx(1.0, abs=1e-6) and orders["rho@0.0005"] == pytest.approx(
        1.0, abs=1e-6
    )
    # u does not change with h: no order to estimate, so it is left out of the reference (and of the errors)
    assert len(skipped) == 1 and skipped[0].startswith("u@0.0005: differences")
    assert set(reference.fields(5e-4, x)) == {"rho", "p"}
    assert np.max(np.abs(reference.displacement(t) - limit_q)) < 1e-11
    assert np.max(np.abs(reference.fields(5e-4, x)["rho"] - limit_rho)) < 1e-11
    errors = run_errors(runs[0][1], reference, t)
    assert "u_l1" not in errors and errors["p_l1"] == pytest.approx(1e-5, rel=1e-4)  # round-off of 1e5 + h
    assert errors["piston_max_m"] == pytest.approx(3e3 * 1e-5 * np.max(np.abs(np.sin(2e3 * t))), rel=1e-6)


def test_exact_reference_applies_only_before_the_first_wave_reaches_a_tube_end():
    ok = exact_reference_for(load_scenario(SEED, ["end_time=1.0e-3"]))
    assert ok.t_valid == pytest.approx(0.5 / 601.4, rel=2e-3)  # the shock reaches the piston at ~0.83 ms
    x = np.linspace(0.0, 1.0, 11)
    assert ok.fields(0.743e-3, x)["p"][0] == 1e5 and ok.fields(0.9e-3, x) is None

    def refused(path, *overrides):
        with pytest.raises(ScenarioError) as info:
            exact_reference_for(load_scenario(path, list(overrides)), "the run r")
        (problem,) = info.value.problems
        assert problem.startswith("reference.exact: does not apply to the run r: ")
        assert problem.endswith("; otherwise use a `run` or `richardson` reference")
        return problem

    assert (
        "its snapshot(s) at 5 ms come after the first wave reaches the tube end x = 0 m at t = 0.8313 ms; "
        "allowed: snapshots before 0.8313 ms" in refused(SEED, "output.snapshot_times=[0.5e-3, 5.0e-3]")
    )
    assert "the piston is not in equilibrium at the start (gas p = 100000.0 Pa, ambient 50000.0 Pa)" in refused(
        SEED, "piston.ambient_pressure=5.0e4"
    )
    assert "the structure starts with x0 = 0.01" in refused(SEED, "structure.parameters.x0=0.01")
    assert "the gas at the left end moves (u = 5.0 m/s)" in refused(RIGID, "fluid.regions[0].u=5.0")
    assert "no output.snapshot_times" in refused(RIGID, "output.snapshot_times=[]")
    three = (
        "fluid.regions=[{x_start: 0.0, x_end: 0.3, rho: 1.0, p: 1.0e5}, {x_start: 0.3, x_end: 0.6, rho: 2.0, "
        "p: 1.0e5}, {x_start: 0.6, x_end: 1.0, rho: 1.0, p: 1.0e5}]"
    )
    assert "the tube has 3 gas region(s); the exact Riemann solution needs exactly 2" in refused(RIGID, three)
