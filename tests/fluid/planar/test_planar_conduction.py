"""The planar heat conduction's stability limit: lambda_i = sum_j m_j v_sig,ij |dW/dr| / rhobar
is its weight of e_i in de_i/dt, and a forward-Euler step of dt = 1 / max lambda makes no new
extremum of e (each new e a convex combination of old ones)."""

import numpy as np

from fluid.planar.pair_kernels import pair_rates
from fluid.planar.pair_list import PlanarPairList

SUPPORT = 3.0  # the Gaussian's


def conduction_only(alpha, alpha_pressure):
    """Rates of a converging, unevenly heated random gas with the pressure term switched off."""
    rng = np.random.default_rng(11)
    n = 300
    x, y = rng.uniform(-1.0, 1.0, n), rng.uniform(-1.0, 1.0, n)
    h = rng.uniform(0.12, 0.2, n)
    vx, vy = -x + rng.normal(0.0, 0.2, n), -y + rng.normal(0.0, 0.2, n)
    e = rng.uniform(0.1, 2.0, n)
    rho, m, p = rng.uniform(0.8, 1.2, n), np.full(n, 4.0 / n), rng.uniform(0.5, 1.5, n)
    pairs = PlanarPairList(n, 16)
    count = pairs.build(x, y, h, n, n, np.zeros(0, dtype=np.int64), 1, SUPPORT, 0, np.zeros(2), np.zeros(2))
    rates = [np.zeros(n) for _ in range(5)]  # ax, ay, dedt, signal, conduction_rate
    walls = np.zeros((0, 5))
    pair_rates(
        *rates[:4], m, vx, vy, rho, np.zeros(n), h, e, p, np.zeros(n), 0.5, n,
        pairs.i, pairs.j, pairs.dx, pairs.dy, pairs.f, count, 0,
        False, 0.0, 0.0, 0.1, True, alpha, alpha_pressure,
        rates[4], np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), walls, np.zeros((0, 2)), np.zeros(0),
    )  # fmt: skip
    return (x, y, vx, vy, e, rho, m, p), pairs, count, rates[2], rates[4]


def test_conduction_rate_is_the_weight_of_e_i_in_its_own_rate():
    (x, y, vx, vy, e, rho, m, p), pairs, count, dedt, rate = conduction_only(3.0, 0.5)
    i, j = pairs.i[:count], pairs.j[:count]
    dx, dy, f = pairs.dx[:count], pairs.dy[:count], pairs.f[:count]
    r = np.hypot(dx, dy)
    rhobar = 0.5 * (rho[i] + rho[j])
    vr = (vx[i] - vx[j]) * dx + (vy[i] - vy[j]) * dy
    vsig = 3.0 * np.maximum(-vr / r, 0.0) + 0.5 * np.sqrt(np.abs(p[i] - p[j]) / rhobar)
    weight = vsig / rhobar * np.abs(f) * r  # |dW/dr| = -f r
    expected = np.bincount(i, m[j] * weight, e.size) + np.bincount(j, m[i] * weight, e.size)
    assert np.allclose(rate, expected, rtol=1e-12, atol=0.0) and rate.max() > 0.0
    flux = weight * (e[i] - e[j])
    assert np.allclose(dedt, -np.bincount(i, m[j] * flux, e.size) + np.bincount(j, m[i] * flux, e.size), atol=1e-12)
    assert abs(np.dot(m, dedt)) < 1e-12 * np.dot(m, np.abs(dedt))  # it only moves heat


def test_a_step_at_the_conduction_limit_makes_no_new_extremum():
    (_, _, _, _, e, *_), pairs, count, dedt, rate = conduction_only(5.0, 0.0)
    i, j = pairs.i[:count], pairs.j[:count]
    low, high = e.copy(), e.copy()  # each particle's range over itself and its neighbours
    np.minimum.at(low, i, e[j])
    np.minimum.at(low, j, e[i])
    np.maximum.at(high, i, e[j])
    np.maximum.at(high, j, e[i])
    stepped = e + dedt / rate.max()
    assert np.all(stepped >= low - 1e-12) and np.all(stepped <= high + 1e-12)
    beyond = e + 3.0 * dedt / rate.max()  # past the limit the bound does not hold
    assert np.any(beyond < low) or np.any(beyond > high)
