"""Helpers shared by the structure tests: the HHT-α amplification matrix derived here, independently
of the package, and trajectory recording."""

import numpy as np

from structure import HHTStepper, piston_model


def hht_amplification(alpha, omega_dt, damping_ratio=0.0):
    """HHT-α amplification matrix of m q̈ + c q̇ + k q = 0 in X = (q, Δt q̇, Δt² q̈), from the scheme.

    With Ω = ωΔt and ζ the damping ratio, the three equations of one step (HHT 1977) are
      A1 + (1+α)(2ζΩ V1 + Ω² Q1) − α(2ζΩ V0 + Ω² Q0) = 0        (equation of motion, m = 1)
      Q1 = Q0 + V0 + (1/2 − β) A0 + β A1                         (Newmark displacement)
      V1 = V0 + (1 − γ) A0 + γ A1                                (Newmark velocity)
    i.e. L X1 = R X0.
    """
    beta, gamma = (1.0 - alpha) ** 2 / 4.0, (1.0 - 2.0 * alpha) / 2.0
    omega2, damping = omega_dt**2, 2.0 * damping_ratio * omega_dt
    left = np.array([[(1 + alpha) * omega2, (1 + alpha) * damping, 1.0], [1.0, 0.0, -beta], [0.0, 1.0, -gamma]])
    right = np.array([[alpha * omega2, alpha * damping, 0.0], [1.0, 1.0, 0.5 - beta], [0.0, 1.0, 1.0 - gamma]])
    return np.linalg.solve(left, right)


def principal_root(matrix):
    """The eigenvalue with positive imaginary part and the largest modulus."""
    eigenvalues = np.linalg.eigvals(matrix)
    complex_roots = eigenvalues[eigenvalues.imag > 0]
    return complex_roots[np.argmax(np.abs(complex_roots))]


def oscillator(period=1.0, mass=1.0, damping_ratio=0.0):
    """An SDOF piston model with the given undamped period and damping ratio."""
    omega = 2.0 * np.pi / period
    stiffness = mass * omega**2
    return piston_model(mass=mass, damping=2.0 * damping_ratio * np.sqrt(stiffness * mass), stiffness=stiffness)


def record(stepper, state, dt, n_steps, load=None):
    """Step n_steps times; ``load(t)`` gives the load (zero if None). Returns the list of states."""
    states = [state]
    zero = np.zeros(state.n_dof)
    for _ in range(n_steps):
        t = state.t
        load_n = zero if load is None else load(t)
        load_np1 = zero if load is None else load(t + dt)
        state = stepper.step(state, dt, load_n, load_np1)
        states.append(state)
    return states


def history(states):
    """Arrays t, q, v, a (q, v, a with shape (n_states, n_dof))."""
    t = np.array([s.t for s in states])
    return t, np.array([s.q for s in states]), np.array([s.v for s in states]), np.array([s.a for s in states])


def free_vibration(alpha, dt_over_period, n_cycles, q0=1.0):
    """Undamped unit-period oscillator released from q0 at rest: (t, q) sampled every step."""
    model = oscillator()
    stepper = HHTStepper(model, alpha=alpha)
    state = stepper.initial_state(0.0, q0, 0.0, 0.0)
    states = record(stepper, state, dt_over_period, int(round(n_cycles / dt_over_period)))
    t, q, _, _ = history(states)
    return t, q[:, 0]
