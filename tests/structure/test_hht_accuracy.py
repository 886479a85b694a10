"""Accuracy against exact solutions: second-order convergence, the paper's piston under a step
load, the sub-stepping of ``advance`` and its load interpolation."""

import math

import numpy as np
import pytest
from structure_test_support import oscillator

from structure import HHTStepper, LinearModel, piston_model

ALPHAS = (0.0, -0.05, -0.1, -0.2, -0.3, -1.0 / 3.0)


def forced_response(t, mass, damping, stiffness, amplitude, forcing, q0, v0):
    """Exact q, q̇, q̈ of m q̈ + c q̇ + k q = F sin(Ω t), q(0) = q0, q̇(0) = v0 (underdamped)."""
    omega = math.sqrt(stiffness / mass)
    zeta = damping / (2 * math.sqrt(stiffness * mass))
    omega_d = omega * math.sqrt(1 - zeta**2)
    gain = amplitude / (stiffness - mass * forcing**2 + 1j * damping * forcing)
    particular_q = (gain * np.exp(1j * forcing * t)).imag
    particular_v = (1j * forcing * gain * np.exp(1j * forcing * t)).imag
    a_cos = q0 - gain.imag
    a_sin = (v0 - forcing * gain.real + zeta * omega * a_cos) / omega_d
    decay = np.exp(-zeta * omega * t)
    homogeneous = decay * (a_cos * np.cos(omega_d * t) + a_sin * np.sin(omega_d * t))
    homogeneous_v = -zeta * omega * homogeneous + decay * omega_d * (
        -a_cos * np.sin(omega_d * t) + a_sin * np.cos(omega_d * t)
    )
    q, v = particular_q + homogeneous, particular_v + homogeneous_v
    return q, v, (amplitude * np.sin(forcing * t) - damping * v - stiffness * q) / mass


MASS, STIFFNESS, ZETA = 1.0, (2 * math.pi) ** 2, 0.05
DAMPING = 2 * ZETA * math.sqrt(STIFFNESS * MASS)
FORCE, FORCING, Q0, V0, T_END = 1.0, 2 * math.pi * 0.37, 0.1, 0.2, 3.0


def sup_errors(alpha, steps_per_period):
    """Largest errors of q, v, a_n against q̈(t_n + αΔt), and of the equilibrium acceleration."""
    model = piston_model(MASS, DAMPING, STIFFNESS)
    stepper = HHTStepper(model, alpha=alpha)
    dt = 1.0 / steps_per_period

    def load(t):
        return FORCE * math.sin(FORCING * t)

    state = stepper.initial_state(0.0, Q0, V0, load(0.0))
    errors = np.zeros(5)
    every = steps_per_period // 20  # compare at the same 60 instants for every Δt
    for n in range(int(T_END * steps_per_period)):
        state = stepper.step(state, dt, load(n * dt), load((n + 1) * dt))
        if (n + 1) % every:
            continue
        t = (n + 1) * dt
        q, v, a = forced_response(t, MASS, DAMPING, STIFFNESS, FORCE, FORCING, Q0, V0)
        _, _, a_shifted = forced_response(t + alpha * dt, MASS, DAMPING, STIFFNESS, FORCE, FORCING, Q0, V0)
        equilibrium = model.equilibrium_acceleration(state.q, state.v, load(t))[0]
        errors = np.maximum(
            errors, np.abs([state.q[0] - q, state.v[0] - v, state.a[0] - a_shifted, equilibrium - a, state.a[0] - a])
        )
    return errors


@pytest.mark.parametrize("alpha", ALPHAS)
def test_global_error_is_second_order(alpha):
    levels = (40, 80, 160, 320)
    errors = np.array([sup_errors(alpha, n) for n in levels])
    log_dt = np.log(1.0 / np.array(levels))
    orders = [np.polyfit(log_dt, np.log(errors[:, i]), 1)[0] for i in range(5)]
    q_order, v_order, shifted_order, equilibrium_order, raw_order = orders
    assert 1.95 < q_order < 2.05
    assert 1.95 < v_order < 2.05
    # a_{n+1} solves the equation of motion at t_{n+1+α}: second order as q̈(t_n + αΔt) ...
    assert 1.95 < shifted_order < 2.05
    # ... and M⁻¹(Q − f(q, v)) is a second-order acceleration at t_n itself.
    assert 1.95 < equilibrium_order < 2.05
    if alpha == 0.0:
        assert 1.95 < raw_order < 2.05
    elif alpha <= -0.1:
        assert raw_order < 1.4  # as q̈(t_n) the HHT acceleration is first order for α < 0
    # Size check: the free response (amplitude ~0.1) after 3 periods at ωΔt = 2π/320 carries a
    # phase error of about 2π·3·(ωΔt)²/12 ≈ 6e-4, i.e. ~6e-5 in q.
    assert errors[-1, 0] < 1e-4


PAPER_MASS, PAPER_DAMPING, PAPER_STIFFNESS = 0.5, 0.01, 1e5


def step_response(t, force):
    """Exact response of the paper's piston at rest to a constant force applied at t = 0."""
    omega = math.sqrt(PAPER_STIFFNESS / PAPER_MASS)
    zeta = PAPER_DAMPING / (2 * math.sqrt(PAPER_STIFFNESS * PAPER_MASS))
    omega_d = omega * math.sqrt(1 - zeta**2)
    decay = np.exp(-zeta * omega * t)
    q = force / PAPER_STIFFNESS * (1 - decay * (np.cos(omega_d * t) + zeta * omega / omega_d * np.sin(omega_d * t)))
    v = force / PAPER_STIFFNESS * decay * (omega**2 / omega_d) * np.sin(omega_d * t)
    return q, v


@pytest.mark.parametrize("alpha", (0.0, -0.1))
def test_paper_piston_step_load_matches_exact_solution(alpha):
    force = -2.0e4  # ≈ the gas pushing on a 0.1 m² piston with Δp = 2e5 Pa (sign: towards −x)
    period = 2 * math.pi * math.sqrt(PAPER_MASS / PAPER_STIFFNESS)
    stepper = HHTStepper(piston_model(PAPER_MASS, PAPER_DAMPING, PAPER_STIFFNESS), alpha=alpha)
    state = stepper.initial_state(0.0, 0.0, 0.0, force)
    static = abs(force) / PAPER_STIFFNESS
    samples = 100 * 20  # 20 periods sampled 100 times each, 20 sub-steps per sample (Δt = T/2000)
    worst, worst_undamped = 0.0, 0.0
    for j in range(1, samples + 1):
        t_end = j * period / 100
        state = stepper.advance(state, t_end, force, force, max_step=period / 2000)
        assert state.t == t_end
        q, v = step_response(t_end, force)
        worst = max(worst, abs(state.q[0] - q) / static, abs(state.v[0] - v) / (static * 2 * math.pi / period))
        undamped = force / PAPER_STIFFNESS * (1 - math.cos(2 * math.pi * t_end / period))
        worst_undamped = max(worst_undamped, abs(state.q[0] - undamped) / static)
    # Phase error of 20 periods at ωΔt = 2π/2000: 2π·20·(ωΔt)²/12 ≈ 1.0e-4 (α = 0) of the amplitude.
    assert worst < 2.5e-4
    # The paper's damper (ζ = 2.2e-5) is resolved: it moves the response by more than the error.
    assert worst_undamped > 4 * worst


def test_static_equilibrium_is_kept_exactly():
    model = LinearModel(np.diag([1.0, 3.0]), [[0.2, -0.1], [-0.1, 0.2]], [[5.0, -2.0], [-2.0, 4.0]])
    load = np.array([1.0, -2.0])
    q_static = np.linalg.solve(model.stiffness_matrix, load)
    for alpha in (0.0, -0.3):
        stepper = HHTStepper(model, alpha=alpha)
        state = stepper.initial_state(0.0, q_static, [0.0, 0.0], load)
        state = stepper.advance(state, 10.0, load, load, max_step=0.37)
        assert np.allclose(state.q, q_static, rtol=1e-13)
        assert np.max(np.abs(state.v)) < 1e-13 and np.max(np.abs(state.a)) < 1e-12


@pytest.mark.parametrize(
    "duration, max_step, substeps", [(1e-3, 3e-4, 4), (1e-3, 1e-3, 1), (0.3, 0.1, 3), (1e-3, 2e-3, 1)]
)
def test_advance_is_equal_substeps_with_linearly_interpolated_load(duration, max_step, substeps):
    stepper = HHTStepper(oscillator(period=2e-3, damping_ratio=0.01), alpha=-0.1)
    start = stepper.initial_state(0.1, 1e-4, 0.0, 5.0)
    load_start, load_end = 5.0, -3.0
    advanced = stepper.advance(start, 0.1 + duration, load_start, load_end, max_step)
    manual, dt = start, (advanced.t - start.t) / substeps
    for j in range(substeps):
        loads = [load_start + (load_end - load_start) * i / substeps for i in (j, j + 1)]
        manual = stepper.step(manual, dt, *loads)
    assert advanced.t == 0.1 + duration  # lands exactly on t_end
    for name in ("q", "v", "a"):
        assert np.allclose(getattr(advanced, name), getattr(manual, name), rtol=1e-13, atol=0)
    assert advanced.load_work == pytest.approx(manual.load_work, rel=1e-12)
    assert advanced.damping_work == pytest.approx(manual.damping_work, rel=1e-12)
    # A different number of sub-steps gives a visibly different state, so the count is tested.
    other = start
    for j in range(substeps + 1):
        loads = [load_start + (load_end - load_start) * i / (substeps + 1) for i in (j, j + 1)]
        other = stepper.step(other, (advanced.t - start.t) / (substeps + 1), *loads)
    assert abs(other.q[0] - advanced.q[0]) > 1e-9 * abs(advanced.q[0])


def test_round_off_in_the_interval_does_not_add_a_substep():
    stepper = HHTStepper(oscillator(), alpha=0.0)
    start = stepper.initial_state(0.7, 0.1, 0.0, 0.0)
    h = 0.1
    t_end = 0.7 + 3 * h  # 0.7 + 0.30000000000000004 - 0.7 != 3 * 0.1 in floating point
    assert (t_end - 0.7) / h > 3.0
    advanced = stepper.advance(start, t_end, 0.0, 0.0, max_step=h)
    manual = start
    for _ in range(3):
        manual = stepper.step(manual, (t_end - 0.7) / 3, 0.0, 0.0)
    assert np.array_equal(advanced.q, manual.q)


def test_substeps_resolve_a_linear_load_ramp_exactly_like_fine_steps():
    """A load linear in time is represented exactly, so sub-stepping inside one coupling interval
    and stepping the same sub-steps with the exact load values agree to round-off, for any α."""
    model = oscillator(period=1.0, damping_ratio=0.02)

    def ramp(t):
        return 3.0 - 2.0 * t

    for alpha in (0.0, -0.25):
        stepper = HHTStepper(model, alpha=alpha)
        coarse = fine = stepper.initial_state(0.0, 0.0, 0.0, ramp(0.0))
        for j in range(10):
            coarse = stepper.advance(coarse, (j + 1) * 0.1, ramp(j * 0.1), ramp((j + 1) * 0.1), max_step=0.01)
        for n in range(100):
            fine = stepper.step(fine, 0.01, ramp(n * 0.01), ramp((n + 1) * 0.01))
        assert coarse.q[0] == pytest.approx(fine.q[0], rel=1e-12)
