"""Nonlinear springs: Newton's convergence on the HHT-α residual, the exact Duffing period, energy."""

import math

import numpy as np
import pytest
from scipy.special import ellipk
from structure_test_support import history, record

from structure import (
    CallableModel,
    CubicSpringModel,
    HHTStepper,
    LinearModel,
    NewtonConvergenceError,
    mechanical_energy,
    tangent_error,
)

MASS, K1 = 0.5, 1e5
OMEGA0 = math.sqrt(K1 / MASS)
PERIOD0 = 2 * math.pi / OMEGA0


def duffing_period(k3, amplitude):
    """Exact period of m q̈ + k1 q + k3 q³ = 0 released from rest at q = amplitude (elliptic K)."""
    omega2 = OMEGA0**2 + k3 / MASS * amplitude**2
    return 4.0 * ellipk(k3 / MASS * amplitude**2 / (2.0 * omega2)) / math.sqrt(omega2)


def upward_crossing_period(t, q):
    up = np.where((q[:-1] < 0) & (q[1:] >= 0))[0]
    crossings = t[up] + (t[up + 1] - t[up]) * (-q[up]) / (q[up + 1] - q[up])
    return (crossings[-1] - crossings[0]) / (len(crossings) - 1)


@pytest.mark.parametrize("alpha", (0.0, -0.3))
@pytest.mark.parametrize(
    "k3, amplitude, dt_over_period", [(1e9, 0.01, 0.1), (1e9, 0.01, 0.2), (-1e9, 0.004, 0.2), (1e11, 0.01, 0.05)]
)
def test_newton_converges_quadratically(alpha, k3, amplitude, dt_over_period):
    model = CubicSpringModel(MASS, 0.01, K1, k3)
    stepper = HHTStepper(model, alpha=alpha, newton_tol=1e-14, newton_max_iter=50)
    dt = dt_over_period * PERIOD0
    start = stepper.initial_state(0.0, amplitude, 0.0, 0.0)
    end, report = stepper.step_with_report(start, dt, 0.0, 0.0)
    assert report.iterations >= 2
    assert report.residuals[-1] <= 1e-14

    # For one DOF R(a) is a cubic polynomial in a_{n+1}, so close to the root the Newton residuals
    # obey |R_{k+1}| = C |R_k|² with C = |R''| / (2 R'²) at the solution.
    q = end.q[0]
    dq_da, dv_da = stepper.beta * dt * dt, stepper.gamma * dt
    first = MASS + (1 + alpha) * (dq_da * (K1 + 3 * k3 * q * q) + dv_da * model.damping)
    second = (1 + alpha) * dq_da**2 * 6 * k3 * q
    constant = abs(second) / (2 * first**2)
    norms = report.residual_norms
    checked = 0
    for k in range(len(norms) - 1):
        # Asymptotic regime (relative residual < 5e-2) and the next residual still far above
        # round-off (~1e-16 relative), where C is measurable.
        if report.residuals[k] < 5e-2 and report.residuals[k + 1] > 1e-13:
            assert norms[k + 1] / norms[k] ** 2 == pytest.approx(constant, rel=0.1)
            checked += 1
    assert checked >= 1


def test_wrong_tangent_converges_only_linearly_and_is_detected():
    k1, k3, alpha, dt, amplitude = K1, 1e9, -0.1, 0.2 * PERIOD0, 0.01

    def force(q, v):
        return k1 * q + k3 * q**3

    right = CallableModel([[MASS]], force, lambda q, v: (np.array([[k1 + 3 * k3 * q[0] ** 2]]), np.zeros((1, 1))))
    wrong = CallableModel([[MASS]], force, lambda q, v: (np.array([[k1 + k3 * q[0] ** 2]]), np.zeros((1, 1))))
    point = (np.array([amplitude]), np.array([0.0]))
    assert tangent_error(right, *point) < 1e-5
    assert tangent_error(wrong, *point) > 0.1

    ratios = {}
    for name, model in (("right", right), ("wrong", wrong)):
        stepper = HHTStepper(model, alpha=alpha, newton_tol=1e-12, newton_max_iter=100)
        end, report = stepper.step_with_report(stepper.initial_state(0.0, amplitude, 0.0, 0.0), dt, 0.0, 0.0)
        r = np.array(report.residuals)
        ratios[name] = r[1:] / r[:-1]
    # Newton: each reduction factor is much smaller than the previous one (superlinear).
    assert np.all(ratios["right"][2:] < 0.1 * ratios["right"][1:-1])
    # A wrong iteration matrix J̃ contracts the error by the constant |1 − J/J̃| at the solution.
    q = end.q[0]
    stiffness_weight = (1 + alpha) * stepper.beta * dt * dt
    true_matrix = MASS + stiffness_weight * (k1 + 3 * k3 * q * q)
    wrong_matrix = MASS + stiffness_weight * (k1 + k3 * q * q)
    assert ratios["wrong"][-3:] == pytest.approx(abs(1 - true_matrix / wrong_matrix), rel=0.02)


@pytest.mark.parametrize("alpha", (0.0, -0.1))
@pytest.mark.parametrize("k3, amplitude", [(1e9, 0.01), (-1e9, 0.004)])
def test_period_converges_to_exact_duffing_period_at_second_order(alpha, k3, amplitude):
    exact = duffing_period(k3, amplitude)
    assert exact != pytest.approx(PERIOD0, rel=0.05)  # the nonlinearity matters
    errors = []
    # Four periods only: for α < 0 the amplitude decays by O(Δt³) per cycle and, the period of a
    # Duffing oscillator depending on the amplitude, a long record mixes a Δt³ term into the error.
    for steps_per_period in (50, 100, 200):
        stepper = HHTStepper(CubicSpringModel(MASS, 0.0, K1, k3), alpha=alpha)
        dt = exact / steps_per_period
        states = record(stepper, stepper.initial_state(0.0, amplitude, 0.0, 0.0), dt, 4 * steps_per_period)
        t, q, _, _ = history(states)
        errors.append(abs(upward_crossing_period(t, q[:, 0]) / exact - 1.0))
    assert errors[-1] < 1e-3
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.9) & (orders < 2.1))


def energies(model, alpha, steps_per_period, n_periods, amplitude=0.01):
    stepper = HHTStepper(model, alpha=alpha)
    dt = PERIOD0 / steps_per_period
    states = record(stepper, stepper.initial_state(0.0, amplitude, 0.0, 0.0), dt, n_periods * steps_per_period)
    energy = np.array([mechanical_energy(model, s) for s in states])
    return energy / energy[0] - 1.0, np.array([s.q[0] for s in states])


@pytest.mark.parametrize("k3, amplitude", [(1e9, 0.01), (-1e9, 0.004)])
def test_trapezoidal_energy_error_is_bounded_and_second_order(k3, amplitude):
    model = CubicSpringModel(MASS, 0.0, K1, k3)
    deviations = []
    for steps_per_period in (50, 100):
        relative, _ = energies(model, 0.0, steps_per_period, 20, amplitude)
        early, late = relative[: 5 * steps_per_period], relative[-5 * steps_per_period :]
        # No secular drift: the last five periods stay within the band of the first five.
        assert np.max(np.abs(late)) <= 1.01 * np.max(np.abs(early))
        deviations.append(np.max(np.abs(relative)))
    assert deviations[0] < 5e-3
    assert math.log2(deviations[0] / deviations[1]) == pytest.approx(2.0, abs=0.1)


@pytest.mark.parametrize("alpha", (-0.1, -0.3))
@pytest.mark.parametrize("k3, amplitude", [(1e9, 0.01), (-1e9, 0.004)])
def test_dissipative_hht_lowers_the_energy_cycle_after_cycle(alpha, k3, amplitude):
    relative, q = energies(CubicSpringModel(MASS, 0.0, K1, k3), alpha, 20, 30, amplitude)
    up = np.where((q[:-1] < 0) & (q[1:] >= 0))[0]
    cycle_means = [relative[up[i] : up[i + 1]].mean() for i in range(len(up) - 1)]
    assert len(cycle_means) > 20
    assert np.all(np.diff(cycle_means) < 0)


def test_newton_on_a_linear_callable_reproduces_the_direct_linear_solution():
    M = np.diag([1.0, 2.0])
    K = np.array([[300.0, -100.0], [-100.0, 200.0]])
    C = 0.01 * K
    direct = HHTStepper(LinearModel(M, C, K), alpha=-0.2)
    newton = HHTStepper(CallableModel(M, lambda q, v: C @ v + K @ q, lambda q, v: (K, C)), alpha=-0.2)
    x = direct.initial_state(0.0, [1.0, 0.0], [0.0, 1.0], [0.5, 0.0])
    y = newton.initial_state(0.0, [1.0, 0.0], [0.0, 1.0], [0.5, 0.0])
    for n in range(200):
        loads = ([0.5 + 0.01 * n, 0.0], [0.5 + 0.01 * (n + 1), 0.0])
        x = direct.step(x, 0.01, *loads)
        y, report = newton.step_with_report(y, 0.01, *loads)
        assert report.iterations == 1  # the residual is linear in a_{n+1}
    for name in ("q", "v", "a"):
        assert np.allclose(
            getattr(x, name), getattr(y, name), rtol=1e-12, atol=1e-12 * np.max(np.abs(getattr(x, name)))
        )
    assert y.damping_work == pytest.approx(x.damping_work, rel=1e-12)
    assert y.load_work == pytest.approx(x.load_work, rel=1e-12)


def test_newton_failure_names_the_step_residual_and_iterations():
    stepper = HHTStepper(CubicSpringModel(MASS, 0.0, K1, 1e11), alpha=-0.1, newton_tol=1e-12, newton_max_iter=3)
    start = stepper.initial_state(0.25, 0.01, 0.0, 0.0)
    with pytest.raises(NewtonConvergenceError) as failure:
        stepper.step(start, 0.25 * PERIOD0, 0.0, 0.0)
    error = failure.value
    assert (error.t, error.dt, error.iterations, error.tolerance) == (0.25, 0.25 * PERIOD0, 3, 1e-12)
    assert error.residual > 1e-12
    message = str(error)
    for text in ("t = 0.25", f"dt = {0.25 * PERIOD0:.6g}", f"{error.residual:.3e}", "3 iteration", "1.000e-12"):
        assert text in message
    # advance reports the failing sub-step, not the whole interval
    with pytest.raises(NewtonConvergenceError) as failure:
        stepper.advance(start, 0.25 + 0.5 * PERIOD0, 0.0, 0.0, max_step=0.25 * PERIOD0)
    assert failure.value.t == 0.25 and failure.value.dt == pytest.approx(0.25 * PERIOD0, rel=1e-12)


def test_non_finite_force_stops_newton_immediately():
    model = CallableModel(
        [[1.0]],
        lambda q, v: np.where(np.abs(q) > 0.5, np.nan, q),
        lambda q, v: (np.eye(1), np.zeros((1, 1))),
    )
    stepper = HHTStepper(model, alpha=0.0)
    with pytest.raises(NewtonConvergenceError, match="non-finite residual"):
        stepper.step(stepper.initial_state(0.0, 0.4, 10.0, 0.0), 0.1, 0.0, 0.0)


@pytest.mark.parametrize("alpha", (0.0, -0.3))
def test_one_dof_float_newton_matches_the_array_newton(alpha):
    """CubicSpringModel runs Newton in floats; the same physics as a CallableModel runs it on
    arrays. Both must give the same states, works and residual histories."""
    m, c, k1, k3 = MASS, 0.3, K1, 1e9
    floats = CubicSpringModel(m, c, k1, k3)
    arrays = CallableModel(
        [[m]],
        lambda q, v: k1 * q + k3 * q**3 + c * v,
        lambda q, v: (np.array([[k1 + 3 * k3 * q[0] ** 2]]), np.array([[c]])),
        damping_force=lambda q, v: c * v,
    )
    x_stepper, y_stepper = HHTStepper(floats, alpha=alpha), HHTStepper(arrays, alpha=alpha)
    assert x_stepper._step_arrays.__name__ != y_stepper._step_arrays.__name__
    x = x_stepper.initial_state(0.0, 0.01, 0.0, 0.0)
    y = y_stepper.initial_state(0.0, 0.01, 0.0, 0.0)
    dt = 0.1 * PERIOD0
    for n in range(100):
        loads = (-50.0 * n, -50.0 * (n + 1))
        x, x_report = x_stepper.step_with_report(x, dt, *loads)
        y, y_report = y_stepper.step_with_report(y, dt, *loads)
        assert x_report.iterations == y_report.iterations
    for name in ("q", "v", "a"):
        assert getattr(x, name)[0] == pytest.approx(getattr(y, name)[0], rel=1e-12)
    assert (x.load_work, x.damping_work) == pytest.approx((y.load_work, y.damping_work), rel=1e-12)


@pytest.mark.parametrize("n_dof", (1, 2))
def test_singular_iteration_matrix_is_reported(n_dof):
    # α = 0, Δt = 1: J = M + βΔt² K_t = I − I = 0 for K_t = −4 I.
    model = CallableModel(
        np.eye(n_dof), lambda q, v: -4.0 * q, lambda q, v: (-4.0 * np.eye(n_dof), np.zeros((n_dof, n_dof)))
    )
    stepper = HHTStepper(model, alpha=0.0)
    start = stepper.initial_state(0.0, np.zeros(n_dof), np.zeros(n_dof), np.zeros(n_dof))
    with pytest.raises(NewtonConvergenceError, match="singular iteration matrix") as failure:
        stepper.step(start, 1.0, np.zeros(n_dof), np.ones(n_dof))
    assert failure.value.iterations == 0
