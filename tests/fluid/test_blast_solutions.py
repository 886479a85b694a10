"""The exact Sedov and Noh solutions against published values and an independent integration."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from fluid.noh import NohSolution
from fluid.sedov import SedovSolution

# Sedov's tables for gamma = 1.4 as reproduced by Kamm (2000, LA-UR-00-6055, Tables I-III):
# (V, lambda, f, g, h), planar, cylindrical and spherical
SEDOV_TABLES = {
    1: [
        (0.54, 0.9420, 0.9156, 0.6659, 0.7915),
        (0.50, 0.7419, 0.6678, 0.2200, 0.4904),
        (0.48, 0.4912, 0.4244, 0.0641, 0.4038),
    ],
    2: [
        (0.41, 0.9802, 0.9645, 0.7653, 0.8659),
        (0.382, 0.8725, 0.7998, 0.2427, 0.5266),
        (0.36, 0.6390, 0.5521, 0.0362, 0.3867),
    ],
    3: [
        (0.33, 0.9913, 0.9814, 0.8379, 0.9109),
        (0.30, 0.8747, 0.7872, 0.1509, 0.4674),
        (0.295, 0.8359, 0.7397, 0.0967, 0.4272),
    ],
}


@pytest.mark.parametrize("geometry", [1, 2, 3])
def test_sedov_profiles_match_sedovs_tables(geometry):
    solution = SedovSolution(1.4, geometry)
    for v, lam, f, g, h in SEDOV_TABLES[geometry]:
        assert np.allclose(solution.profiles(v), (lam, f, g, h), rtol=0, atol=2e-4)


def test_sedov_energy_constants_match_the_classic_values():
    # E = alpha rho0 r_s^(j+2) / t^2: Taylor's spherical 0.851 for air (gamma = 1.4), Sedov's
    # cylindrical 0.984, and the spherical xi_0 = alpha^(-1/5) = 1.15167 for gamma = 5/3
    assert SedovSolution(1.4, 3).alpha == pytest.approx(0.851072, abs=1e-6)
    assert SedovSolution(1.4, 2).alpha == pytest.approx(0.984, abs=5e-4)
    assert SedovSolution(5 / 3, 3).alpha ** -0.2 == pytest.approx(1.15167, abs=1e-5)


def self_similar_ode(gamma, j):
    """The Euler equations in the self-similar variables (f, g, h) of lambda = r / r_s, with
    u = u_s f, rho = rho_s g, p = p_s h: continuity, momentum and entropy, solved for the three
    derivatives (an integration independent of Sedov's closed form)."""
    delta = 2.0 / (j + 2.0)
    kappa = 2.0 / (gamma + 1.0)  # u_s / D
    pi0 = 2.0 * (gamma - 1.0) / (gamma + 1.0) ** 2  # p_s / (rho_s D^2)

    def rhs(lam, y):
        f, g, h = y
        w = kappa * f - lam
        matrix = np.array([[kappa * g, w, 0.0], [kappa * w, 0.0, pi0 / g], [0.0, -gamma * w / g, w / h]])
        rhs_ = -np.array(
            [kappa * g * (j - 1) * f / lam, kappa * (delta - 1.0) / delta * f, 2.0 * (delta - 1.0) / delta]
        )
        return np.linalg.solve(matrix, rhs_)

    return rhs


def test_cylindrical_sedov_for_gamma_five_thirds_matches_a_direct_integration():
    gamma, j = 5.0 / 3.0, 2
    solution = SedovSolution(gamma, j)
    ode = solve_ivp(
        self_similar_ode(gamma, j),
        (1.0, 0.02),
        [1.0, 1.0, 1.0],
        method="LSODA",
        rtol=1e-11,
        atol=1e-13,
        dense_output=True,
    )
    assert ode.success
    lam = np.array([0.95, 0.8, 0.6, 0.4, 0.2])
    v = solution._v_at(lam)
    _, f, g, h = solution.profiles(v)
    assert np.allclose(ode.sol(lam), [f, g, h], rtol=1e-6, atol=1e-9)
    # the energy constant from the integrated profiles (the core below 0.02 holds h ~ const)
    integral, _ = quad(
        lambda s: (lambda y: (y[1] * y[0] ** 2 + y[2]) * s)(ode.sol(s)), 0.02, 1.0, limit=200, epsrel=1e-10
    )
    integral += 0.5 * 0.02**2 * ode.sol(0.02)[2]
    alpha = 8.0 * 2.0 * math.pi / (16.0 * (gamma * gamma - 1.0)) * integral
    assert solution.alpha == pytest.approx(alpha, rel=1e-6)


@pytest.mark.parametrize("gamma, geometry", [(1.4, 2), (5 / 3, 2), (5 / 3, 3)])
def test_sedov_sampled_profiles_hold_the_blast_energy(gamma, geometry):
    solution = SedovSolution(gamma, geometry, energy=2.5, rho0=1.3)
    t = 0.1
    shock = solution.shock_radius(t)
    r = np.linspace(0.0, shock * (1 - 1e-12), 40001)
    s = solution.sample(r, t)
    density = 0.5 * s.rho * s.u**2 + s.p / (gamma - 1.0)
    surface = {2: 2 * math.pi * r, 3: 4 * math.pi * r * r}[geometry]
    assert np.trapezoid(density * surface, r) == pytest.approx(2.5, rel=2e-4)
    post = solution.post_shock(t)
    assert float(post.rho) == pytest.approx(1.3 * (gamma + 1) / (gamma - 1))
    ahead = solution.sample(np.array([1.01 * shock]), t)
    assert (ahead.rho[0], ahead.u[0], ahead.p[0]) == (1.3, 0.0, 0.0)


def test_noh_cylindrical_five_thirds_has_the_textbook_values_and_conserves_mass():
    noh = NohSolution()
    assert noh.post_shock_density == pytest.approx(16.0)
    assert noh.post_shock_pressure == pytest.approx(16.0 / 3.0)
    assert noh.shock_speed == pytest.approx(1.0 / 3.0)
    t, outer = 0.6, 1.0
    # everything that started within outer + u0 t is within outer at t
    mass, _ = quad(
        lambda r: float(noh.sample(np.array([r]), t).rho[0]) * 2 * math.pi * r,
        0.0,
        outer,
        points=[noh.shock_radius(t)],
        limit=200,
    )
    assert mass == pytest.approx(math.pi * (outer + t) ** 2, rel=1e-9)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: SedovSolution(2.0), "gamma = 2.0"),
        (lambda: SedovSolution(1.4, geometry=4), "geometry = 4"),
        (lambda: SedovSolution(1.4, energy=0.0), "energy = 0.0"),
        (lambda: NohSolution(gamma=1.0), "gamma = 1.0"),
        (lambda: NohSolution(u0=-1.0), "u0 = -1.0"),
    ],
)
def test_bad_parameters_are_named(make, message):
    with pytest.raises(ValueError, match=message):
        make()
