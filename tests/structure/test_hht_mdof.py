"""Several degrees of freedom: natural frequencies measured from free vibration against
scipy.linalg.eigh."""

import math

import numpy as np
import pytest
from scipy.linalg import eigh
from structure_test_support import hht_amplification, history, principal_root, record

from structure import HHTStepper, LinearModel


def chain():
    """Wall – k1 – m1 – k2 – m2 – k3 – m3 – k4 – wall."""
    masses = np.array([1.0, 2.0, 1.5])
    springs = np.array([400.0, 300.0, 200.0, 100.0])
    K = np.diag(springs[:-1] + springs[1:]) - np.diag(springs[1:-1], 1) - np.diag(springs[1:-1], -1)
    return LinearModel(np.diag(masses), np.zeros((3, 3)), K)


def spectral_peaks(t, q, count):
    """Angular frequencies of the ``count`` strongest peaks of the summed spectra of the channels
    (Hann window, 16× zero padding, Gaussian interpolation of the peak)."""
    dt = t[1] - t[0]
    window = np.hanning(len(t))
    n_fft = 16 * len(t)
    spectrum = sum(np.abs(np.fft.rfft(q[:, j] * window, n_fft)) for j in range(q.shape[1]))
    omega = 2 * math.pi * np.fft.rfftfreq(n_fft, dt)
    peaks = [i for i in range(1, len(spectrum) - 1) if spectrum[i - 1] < spectrum[i] > spectrum[i + 1]]
    peaks = sorted(sorted(peaks, key=lambda i: -spectrum[i])[:count])
    found = []
    for i in peaks:
        left, centre, right = np.log(spectrum[i - 1 : i + 2])
        found.append(omega[i] + 0.5 * (left - right) / (left - 2 * centre + right) * (omega[1] - omega[0]))
    return np.array(found)


@pytest.mark.parametrize("alpha", (0.0, -0.1))
def test_natural_frequencies_from_free_vibration_match_eigh(alpha):
    model = chain()
    omega = np.sqrt(eigh(model.stiffness_matrix, model.mass_matrix, eigvals_only=True))
    assert np.allclose(model.natural_frequencies(), omega, rtol=1e-12)
    dt = 2 * math.pi / omega[-1] / 40
    n_steps = int(50 * 2 * math.pi / omega[0] / dt)  # 50 periods of the slowest mode
    stepper = HHTStepper(model, alpha=alpha)
    start = stepper.initial_state(0.0, [0.01, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    t, q, _, _ = history(record(stepper, start, dt, n_steps))
    measured = spectral_peaks(t[50:], q[50:], 3)

    # Undamped modes decouple, so mode i oscillates at the discrete frequency of the scalar
    # scheme at Ω_i = ω_i Δt: arg λ(Ω_i) / Δt.
    discrete = np.array([np.angle(principal_root(hht_amplification(alpha, w * dt))) / dt for w in omega])
    if alpha == 0.0:
        assert np.allclose(discrete, 2 / dt * np.arctan(omega * dt / 2), rtol=1e-13)  # trapezoidal rule
    assert np.allclose(measured, discrete, rtol=1e-6)
    # And directly against eigh: the only difference is the period elongation, < 3e-3 at ω_max Δt = 2π/40.
    assert np.all(np.abs(measured / omega - 1) < 3e-3)
    assert np.all(measured < omega)  # HHT-α lengthens periods
