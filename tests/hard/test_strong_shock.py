"""Strong shock (scenarios/hard/strong_shock.yaml): pressure ratio 1e4, Toro's test 3 type.

The coupling holds: the run finishes, the piston stays where the reflected shock's load can put
it, no particle passes the piston or the far wall, and the coupling itself creates no energy.
Two fluid-solver weaknesses this case found are fixed (docs/measurements/fluid.md, "Robustness"):

- the paper's energy equation (22) gave the last cold particle at the contact half of the hot one's
  expansion work, so it went to e < 0 within four CFL steps and was pulled past its neighbour; the
  fluid's default energy equation ("compatible", de_i = p_i/rho_i^2 d rho_i) keeps every particle's
  e > 0 and the particles in order;
- the MLS extrapolation of the wall pressure went negative (-1.1e5 Pa) as the shock arrived and
  overshot the exact reflected pressure by 21 % (the first particles' pressure oscillates after the
  reflection): the default wall pressure is now the mirror ghosts' pressure push, 3.68e6 Pa as
  exactly reflected, and the energy balance closes.
"""

import numpy as np
import pytest
from hard_support import (
    assert_bounded,
    assert_finished_and_finite,
    assert_impermeable,
    assert_ordered,
    assert_positive,
    balance_problems,
    run_case,
)

from fluid.riemann import GasState, piston_shock, solve_riemann

pytestmark = pytest.mark.slow  # a hard case runs the project's FMUs for seconds

AREA, STIFFNESS = 0.01, 1.0e6


def exact_reflected_pressure():
    incident = solve_riemann((1.0, 0.0, 1e2), (1.0, 0.0, 1e6))
    post = GasState(incident.rho_star_left, incident.u_star, incident.p_star)
    return piston_shock(post, 0.0, gas_side="right").behind.p, 0.5 / abs(incident.left_wave.head_speed)


@pytest.fixture(scope="module")
def strong(tmp_path_factory):
    return run_case("strong_shock", tmp_path_factory.mktemp("strong"))


def test_strong_shock_run_finishes_impermeable_and_bounded(strong):
    summary, res, scenario = strong
    assert_finished_and_finite(summary, res)
    assert_impermeable(res, scenario)
    p_reflected, arrival = exact_reflected_pressure()
    # a spring under a step load overshoots at most to twice its static deflection
    assert_bounded(res, -2.0 * AREA * (p_reflected - 1e2) / STIFFNESS, 1e-6)
    t, p = res["interface/time"], res["interface/pressure"]
    assert np.all(p[t < 0.95 * arrival] < 1.1e2)  # nothing reaches the piston before the shock
    assert p[t > arrival].max() > p_reflected  # the reflected shock does


def test_strong_shock_coupling_creates_no_energy(strong):
    summary, _, _ = strong
    balance = summary.extras["energy_balance"]
    coupling = (
        balance["contributors_max_abs_J"]["interface_energy"] + balance["contributors_max_abs_J"]["ambient_mismatch"]
    )
    assert coupling < 1e-6 * balance["scale_J"]
    assert summary.extras["strategy"]["flagged_steps"] == 0


def test_strong_shock_keeps_density_pressure_and_energy_positive(strong):
    _, res, _ = strong
    assert_positive(res)


def test_strong_shock_particles_keep_their_order(strong):
    _, res, _ = strong
    assert_ordered(res)


def test_strong_shock_closes_the_energy_balance(strong):
    summary, _, _ = strong
    problems = balance_problems(summary, "implicit")
    assert not problems, "; ".join(problems)
