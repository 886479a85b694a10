"""The force on the structure's time scale (cosim.force_trend): what a step leaves unresolved and the
low-passed curvature, on forces whose answers are known."""

import math

import numpy as np
import pytest

from cosim.force_trend import CUTOFF_FACTOR, ForceTrend, cutoff


def feed(times, forces, cut):
    trend = ForceTrend(forces[0])
    out = [trend.advance(t1 - t0, f, cut) for t0, t1, f in zip(times, times[1:], forces[1:])]
    return trend, out


def test_a_parabola_at_unequal_steps_is_resolved_and_its_curvature_exact():
    """The divided second difference of unequal steps is exact on a parabola, whatever the steps;
    the unresolved change is then F'' h (h + h_prev) / 2, the deviation from the straight line."""
    rng = np.random.default_rng(1)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-6, 5e-6, 400))])
    curvature = 3.0e9  # N/s^2
    forces = 7.0 + 2.0e3 * times + 0.5 * curvature * times**2
    trend, unresolved = feed(times, forces, cut=1e6)  # a cutoff far above 1/h: no smoothing
    h, previous = np.diff(times)[1:], np.diff(times)[:-1]
    assert trend.curvature == pytest.approx(curvature, rel=1e-6)
    assert np.allclose(unresolved[1:], curvature * h * (h + previous) / 2, rtol=1e-5)
    assert unresolved[0] == 0.0  # the first step has no line to depart from


def test_a_jump_is_unresolved_in_its_step_and_an_oscillation_leaves_the_trend():
    h = 1e-5
    times = np.arange(200) * h
    jump = np.where(times > 1e-3 + 0.3 * h, 5.0e3, 0.0)
    _, unresolved = feed(times, jump, cut=1e3)
    k = int(np.argmax(unresolved))
    assert times[k] < 1e-3 + 0.3 * h < times[k + 1] and unresolved[k] == pytest.approx(5.0e3)
    # a fast oscillation (the SPH wall mode: 25 N, 30 us) on a slow parabola: the trend keeps it
    # attenuated like cutoff / frequency, where the raw second difference keeps all of it
    times = np.arange(4000) * 2.5e-6
    omega = 2 * math.pi / 3e-5
    forces = 0.5 * 1.0e8 * times**2 + 25.0 * np.sin(omega * times)
    cut = cutoff(0.5, 1e5, math.sqrt(1e5 / 0.5), 1e-2)
    amplitude = 25.0 * omega**2  # the oscillation's own curvature
    residuals = []
    for c in (cut, 1e12):
        trend = ForceTrend(forces[0])
        for t0, t1, f in zip(times, times[1:], forces[1:]):
            trend.advance(t1 - t0, f, c)
            residuals.append((c, abs(trend.curvature - 1.0e8)))
    filtered = max(r for c, r in residuals[len(residuals) // 4 : len(residuals) // 2] if c == cut)
    raw = max(r for c, r in residuals[len(residuals) // 2 :])
    assert filtered < 1.5 * cut / omega * amplitude and raw > 0.5 * amplitude


def test_the_cutoff_is_ten_times_the_structures_bandwidth():
    m, k = 0.5, 1e5
    omega = math.sqrt(k / m)
    assert cutoff(m, k, omega, 1e-2) == pytest.approx(CUTOFF_FACTOR * omega)  # an oscillator: omega
    c = 1e3  # overdamped: the displacement answers at k / c
    assert cutoff(m, k, c / m, 1e-2) == pytest.approx(CUTOFF_FACTOR * k / c)
    assert cutoff(m, 0.0, omega, 1e-2) == pytest.approx(CUTOFF_FACTOR / 1e-2)  # no spring: the run's length
