"""Period elongation, amplitude decay and spectral radius of HHT-α, measured by stepping, against
the eigenvalues of the amplification matrix derived in the tests (structure_test_support)."""

import math

import numpy as np
import pytest
from structure_test_support import free_vibration, hht_amplification, principal_root

from structure import HHTStepper, StructureState, amplification_matrix, piston_model, spectral_properties

DT_OVER_PERIOD = (0.01, 0.05, 0.1)
ALPHAS = (0.0, -0.1, -0.3)
N_CYCLES = 40
SKIP_STEPS = 30  # the spurious root (|λ3| <= 0.013 here) is below 1e-50 after 30 steps


def theory(alpha, dt_over_period):
    root = principal_root(hht_amplification(alpha, 2 * math.pi * dt_over_period))
    phase = np.angle(root)
    return 2 * math.pi * dt_over_period / phase - 1.0, 1.0 - abs(root) ** (2 * math.pi / phase)


def linear_prediction_root(q):
    """Fit q_{n+1} = p1 q_n + p2 q_{n-1} by least squares: exact for a sampled damped sinusoid."""
    design = np.column_stack((q[1:-1], q[:-2]))
    p1, p2 = np.linalg.lstsq(design, q[2:], rcond=None)[0]
    roots = np.roots([1.0, -p1, -p2])
    return roots[np.argmax(roots.imag)]


def zero_crossing_period(t, q):
    up = np.where((q[:-1] < 0) & (q[1:] >= 0))[0]
    crossings = t[up] + (t[up + 1] - t[up]) * (-q[up]) / (q[up + 1] - q[up])
    return (crossings[-1] - crossings[0]) / (len(crossings) - 1)


def cycle_amplitude(t, q, start, n_samples, omega):
    window = slice(start, start + n_samples)
    basis = np.column_stack((np.cos(omega * t[window]), np.sin(omega * t[window])))
    return float(np.hypot(*np.linalg.lstsq(basis, q[window], rcond=None)[0]))


@pytest.mark.parametrize("alpha", ALPHAS)
@pytest.mark.parametrize("dt_over_period", DT_OVER_PERIOD)
def test_period_elongation_and_amplitude_decay_match_amplification_matrix(alpha, dt_over_period):
    t, q = free_vibration(alpha, dt_over_period, N_CYCLES)
    elongation, decay = theory(alpha, dt_over_period)

    # 1) The stepped response satisfies the recurrence of the principal roots to round-off.
    root = linear_prediction_root(q[SKIP_STEPS:])
    phase = np.angle(root)
    assert 2 * math.pi * dt_over_period / phase - 1.0 == pytest.approx(elongation, abs=1e-11)
    assert 1.0 - abs(root) ** (2 * math.pi / phase) == pytest.approx(decay, abs=1e-11)

    # 2) Direct measurements: the period between upward zero crossings (linear interpolation,
    #    measured error <= 6e-4 of the elongation) and the amplitude of a sinusoid fitted to the
    #    first and the last cycle (measured error <= 3e-3 of the decay).
    period = zero_crossing_period(t, q)
    assert period - 1.0 == pytest.approx(elongation, rel=2e-3)
    samples_per_cycle = int(round(period / dt_over_period))
    first, last = SKIP_STEPS, len(q) - samples_per_cycle - 1
    ratio = cycle_amplitude(t, q, last, samples_per_cycle, 2 * math.pi / period) / cycle_amplitude(
        t, q, first, samples_per_cycle, 2 * math.pi / period
    )
    measured_decay = 1.0 - ratio ** ((period / dt_over_period) / (last - first))
    assert measured_decay == pytest.approx(decay, rel=1e-2, abs=1e-7)


def test_elongation_and_decay_grow_with_step_and_dissipation():
    """The table the README quotes is ordered as the theory says: both grow with Δt, decay with −α."""
    table = {(r, a): theory(a, r) for r in DT_OVER_PERIOD for a in ALPHAS}
    for alpha in ALPHAS:
        elongations = [table[(r, alpha)][0] for r in DT_OVER_PERIOD]
        assert elongations == sorted(elongations)
    for r in DT_OVER_PERIOD:
        assert abs(table[(r, 0.0)][1]) < 1e-12
        decays = [table[(r, a)][1] for a in ALPHAS]
        assert decays == sorted(decays)


@pytest.mark.parametrize("alpha", (0.0, -0.05, -0.1, -0.3, -1.0 / 3.0))
@pytest.mark.parametrize("omega_dt", (0.01, 0.3, 1.0, 3.0, 100.0))
def test_package_closed_form_matches_matrix_derived_from_the_scheme(alpha, omega_dt):
    assert np.allclose(
        amplification_matrix(alpha, omega_dt), hht_amplification(alpha, omega_dt), rtol=1e-13, atol=1e-13
    )


def stepped_amplification_matrix(alpha, omega_dt, damping_ratio=0.0):
    """Columns = one step of the stepper (dt = 1, m = 1, k = Ω²) from the unit states (q, v, a)."""
    model = piston_model(mass=1.0, damping=2.0 * damping_ratio * omega_dt, stiffness=omega_dt**2)
    stepper = HHTStepper(model, alpha=alpha)
    columns = []
    for unit in np.eye(3):
        after = stepper.step(StructureState(0.0, unit[0], unit[1], unit[2]), 1.0, 0.0, 0.0)
        columns.append([after.q[0], after.v[0], after.a[0]])
    return np.array(columns).T


@pytest.mark.parametrize("alpha", (0.0, -0.1, -0.3, -1.0 / 3.0))
@pytest.mark.parametrize("omega_dt", (0.1, 1.0, 10.0))
@pytest.mark.parametrize("damping_ratio", (0.0, 0.05, 1.0))
def test_one_step_of_the_stepper_is_the_amplification_matrix(alpha, omega_dt, damping_ratio):
    stepped = stepped_amplification_matrix(alpha, omega_dt, damping_ratio)
    expected = hht_amplification(alpha, omega_dt, damping_ratio)
    assert np.allclose(stepped, expected, rtol=1e-12, atol=1e-12 * np.max(np.abs(expected)))


@pytest.mark.parametrize("alpha", (0.0, -0.1, -0.3, -1.0 / 3.0))
def test_high_frequency_spectral_radius(alpha):
    limit = (1 + alpha) / (1 - alpha)
    # As Ω → ∞ the equation of motion reduces to (1+α) q1 = α q0 + O(1/Ω²); the limit matrix:
    beta, gamma = (1 - alpha) ** 2 / 4, (1 - 2 * alpha) / 2
    left = np.array([[1 + alpha, 0, 0], [1, 0, -beta], [0, 1, -gamma]])
    right = np.array([[alpha, 0, 0], [1, 1, 0.5 - beta], [0, 1, 1 - gamma]])
    assert np.max(np.abs(np.linalg.eigvals(np.linalg.solve(left, right)))) == pytest.approx(limit, rel=1e-12)

    distances = []
    for omega_dt in (1e2, 1e4, 1e6):
        radius = np.max(np.abs(np.linalg.eigvals(stepped_amplification_matrix(alpha, omega_dt))))
        assert radius == pytest.approx(spectral_properties(alpha, omega_dt).spectral_radius, rel=1e-6)
        distances.append(abs(radius - limit))
    assert distances[0] > distances[1] > distances[2] or max(distances) < 1e-9
    # α = −1/3 has a triple root at infinity, so it is approached slowest, as Ω^(-2/3).
    assert distances[2] < (1e-4 if alpha == -1.0 / 3.0 else 1e-8)


@pytest.mark.parametrize("alpha", (0.0, -0.1, -0.3, -1.0 / 3.0))
def test_unconditional_stability(alpha):
    for omega_dt in np.geomspace(1e-3, 1e5, 60):
        assert spectral_properties(alpha, omega_dt).spectral_radius <= 1.0 + 1e-12
