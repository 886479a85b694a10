"""Energy: exact conservation by the trapezoidal rule, HHT-α's monotone algorithmic energy, and the
discrete energy balance with load and damping work."""

import math

import numpy as np
import pytest
from structure_test_support import history, oscillator, record

from structure import HHTStepper, LinearModel, mechanical_energy, numerical_dissipation, piston_model


def chain_model(damping_scale=0.0):
    """Three masses between two walls, four springs: a fixed-fixed chain."""
    masses = np.array([1.0, 2.0, 1.5])
    springs = np.array([400.0, 300.0, 200.0, 100.0])
    K = np.diag(springs[:-1] + springs[1:]) - np.diag(springs[1:-1], 1) - np.diag(springs[1:-1], -1)
    return LinearModel(np.diag(masses), damping_scale * K, K)


N_STEPS = 5000
# Each step commits a few ulps of relative error; an error that is not round-off (a discretisation
# drift) would be many orders larger (α = −0.001 removes ~1e-4 of the energy here).
ROUND_OFF = 10 * N_STEPS * np.finfo(float).eps


def relative_energy_drift(model, stepper, state, dt):
    states = record(stepper, state, dt, N_STEPS)
    energy = np.array([mechanical_energy(model, s) for s in states])
    return np.max(np.abs(energy / energy[0] - 1.0))


@pytest.mark.parametrize("omega_dt", (0.05, 0.6, 10.0))
def test_trapezoidal_rule_conserves_energy_to_round_off(omega_dt):
    model = oscillator()
    stepper = HHTStepper(model, alpha=0.0)
    dt = omega_dt / (2 * math.pi)
    assert relative_energy_drift(model, stepper, stepper.initial_state(0.0, 1.0, 0.3, 0.0), dt) < ROUND_OFF

    chain = chain_model()
    stepper = HHTStepper(chain, alpha=0.0)
    start = stepper.initial_state(0.0, [0.01, -0.02, 0.005], [0.1, 0.0, -0.2], [0.0, 0.0, 0.0])
    assert relative_energy_drift(chain, stepper, start, omega_dt / chain.natural_frequencies()[-1]) < ROUND_OFF


def test_slight_numerical_damping_is_far_above_round_off():
    model = oscillator()
    stepper = HHTStepper(model, alpha=-0.001)
    drift = relative_energy_drift(model, stepper, stepper.initial_state(0.0, 1.0, 0.3, 0.0), 0.6 / (2 * math.pi))
    assert drift > 1e3 * ROUND_OFF


def algorithmic_energy(model, alpha, dt, states):
    """HHT-α's energy for m q̈ + K q = 0, per state, and the dissipation of each step.

    From the scheme, with μ = α(1/2 + α) <= 0, d_n = q_n − q_{n−1} (d_0 = 0 when a_0 is the
    equilibrium acceleration) and the jumps Δd = d_{n+1} − d_n, Δa = a_{n+1} − a_n:

      E_n = ½ vMv + ½ qKq + ½|μ| dKd + (α²/8) Δt² aMa,
      E_{n+1} − E_n = −½|μ| ΔdKΔd − |α|(α²/4) Δt² ΔaMΔa  <= 0.
    """
    M, K = model.mass_matrix, model.stiffness_matrix
    mu = abs(alpha * (0.5 + alpha))
    _, q, v, a = history(states)
    d = np.vstack((np.zeros((1, q.shape[1])), np.diff(q, axis=0)))

    def quad(x, A):
        return np.einsum("ni,ij,nj->n", x, A, x)

    energy = 0.5 * quad(v, M) + 0.5 * quad(q, K) + 0.5 * mu * quad(d, K) + alpha**2 / 8 * dt**2 * quad(a, M)
    jumps_d, jumps_a = np.diff(d, axis=0), np.diff(a, axis=0)
    dissipation = 0.5 * mu * quad(jumps_d, K) + abs(alpha) * alpha**2 / 4 * dt**2 * quad(jumps_a, M)
    return energy, dissipation


@pytest.mark.parametrize("alpha", (-0.05, -0.1, -0.3, -1.0 / 3.0))
@pytest.mark.parametrize("omega_dt", (0.06, 0.6, 6.0))
@pytest.mark.parametrize("system", ("sdof", "chain"))
def test_hht_energy_decays_monotonically(alpha, omega_dt, system):
    if system == "sdof":
        model = oscillator()
        q0, v0 = [1.0], [0.3]
    else:
        model = chain_model()
        q0, v0 = [0.01, -0.02, 0.005], [0.1, 0.0, -0.2]
    dt = omega_dt / model.natural_frequencies()[-1]
    stepper = HHTStepper(model, alpha=alpha)
    states = record(stepper, stepper.initial_state(0.0, q0, v0, np.zeros(len(q0))), dt, 2000)
    energy, dissipation = algorithmic_energy(model, alpha, dt, states)
    mechanical = np.array([mechanical_energy(model, s) for s in states])

    # The stepper satisfies HHT's discrete energy identity to round-off, step by step ...
    assert np.allclose(np.diff(energy), -dissipation, rtol=0, atol=1e-13 * energy[0])
    # ... so this energy never increases and bounds the mechanical energy,
    assert np.all(np.diff(energy) <= 1e-14 * energy[0])
    assert np.all(mechanical <= energy * (1 + 1e-14))
    assert energy[-1] < energy[0]
    # which therefore cannot exceed its start by more than the (α²/8)Δt² aMa term of E_0.
    assert np.max(mechanical) <= energy[0] * (1 + 1e-14)


def test_mechanical_energy_alone_is_not_monotone_for_alpha_negative():
    """Why the test above needs the algorithmic energy: ½mv² + ½kq² itself fluctuates within a
    cycle (Krenk 2006) and rises on many steps, while its mean over each cycle decays."""
    model = oscillator()
    stepper = HHTStepper(model, alpha=-0.1)
    states = record(stepper, stepper.initial_state(0.0, 1.0, 0.0, 0.0), 0.05, 2000)
    mechanical = np.array([mechanical_energy(model, s) for s in states])
    assert np.count_nonzero(np.diff(mechanical) > 0) > 0.2 * len(states)
    q = np.array([s.q[0] for s in states])
    up = np.where((q[:-1] < 0) & (q[1:] >= 0))[0]
    cycle_means = [mechanical[up[i] : up[i + 1]].mean() for i in range(len(up) - 1)]
    assert len(cycle_means) > 50
    assert np.all(np.diff(cycle_means) < 0)


@pytest.mark.parametrize("system", ("sdof", "chain"))
def test_energy_balance_closes_for_trapezoidal_rule_with_load_and_damping(system):
    if system == "sdof":
        model = piston_model(0.5, 3.0, 1e5)
        q0, v0 = [0.001], [0.5]

        def load(t):
            return np.array([200.0 * math.sin(300.0 * t) + 50.0])

        dt, t_end, max_step = 1e-3, 0.5, 2.5e-4
    else:
        model = chain_model(damping_scale=0.002)
        q0, v0 = [0.01, -0.02, 0.005], [0.1, 0.0, -0.2]

        def load(t):
            return np.array([1.0, -0.5 * t, 2.0 * math.cos(7.0 * t)])

        dt, t_end, max_step = 0.01, 5.0, 0.0025
    stepper = HHTStepper(model, alpha=0.0)
    start = state = stepper.initial_state(0.0, q0, v0, load(0.0))
    scale = 0.0
    for j in range(int(round(t_end / dt))):
        state = stepper.advance(state, (j + 1) * dt, load(j * dt), load((j + 1) * dt), max_step)
        scale = max(scale, mechanical_energy(model, state), abs(state.load_work), state.damping_work)
    assert state.damping_work > 0.1 * scale  # both works are significant ...
    assert abs(state.load_work) > 0.1 * scale
    assert abs(numerical_dissipation(model, start, state)) < 1e-12 * scale  # ... and the balance closes


@pytest.mark.parametrize("alpha", (-0.1, -0.3))
def test_energy_removed_by_alpha_methods_is_positive_and_third_order(alpha):
    """Free undamped vibration over five periods: HHT-α removes energy, and the amount falls as
    Δt³ (the amplitude decay per cycle is O((ωΔt)³)).

    With a damper the balance defect also holds the difference between the trapezoidal damper work
    and the α-weighted damping force the scheme applies: O(ζ(ωΔt)²), of either sign.
    """
    model = oscillator()
    removed = []
    for steps_per_period in (40, 80, 160):
        stepper = HHTStepper(model, alpha=alpha)
        start = stepper.initial_state(0.0, 1.0, 0.0, 0.0)
        end = stepper.advance(start, 5.0, 0.0, 0.0, max_step=1.0 / steps_per_period)
        removed.append(numerical_dissipation(model, start, end) / mechanical_energy(model, start))
    assert removed[0] > removed[1] > removed[2] > 0
    orders = np.log2(np.array(removed[:-1]) / np.array(removed[1:]))
    assert np.all(np.abs(orders - 3.0) < 0.1)
