"""Near vacuum (scenarios/hard/near_vacuum.yaml): the piston withdraws at 2.67 c (Toro's test 2).

The gas expands to 2.2 % of its density at the piston (exact). The particles stay positive,
ordered and inside the tube, and the heavy piston keeps its speed. The wall pressure is no longer
negative (the MLS extrapolation gave -4.4e4 Pa; the default is now the mirror ghosts' pressure
push, docs/measurements/fluid.md, "Robustness"), but two limits of the discretisation remain (strict
xfails): the 300-particle gas cannot follow the piston at first, so a vacuum gap opens and the wall
pressure is exactly 0 for three communication steps; and the impulsive start makes the SPH wall
force fall from 1e5 Pa to ~0 inside the first step, which the master's trapezoid over that step
cannot see: that one step is the whole energy-balance error (after it the wall-work mismatch grows
by 0.016 J over 59 steps), and the structure integrator's error of the same load drop is 3.2 % of
the gross wall work by itself. Closing it needs the transient resolved (a coupling step below
~0.2 us, or a piston start that is not impulsive), not another wall-pressure estimate.
"""

import numpy as np
import pytest
from hard_support import (
    assert_bounded,
    assert_finished_and_finite,
    assert_impermeable,
    assert_ordered,
    balance_problems,
    positivity_problems,
    run_case,
)

from fluid.riemann import solve_riemann

pytestmark = pytest.mark.slow  # a hard case runs the project's FMUs for seconds

U, END = 1000.0, 0.6e-3


@pytest.fixture(scope="module")
def vacuum(tmp_path_factory):
    return run_case("near_vacuum", tmp_path_factory.mktemp("vacuum"))


def test_near_vacuum_run_finishes_with_positive_ordered_gas_inside_the_tube(vacuum):
    summary, res, scenario = vacuum
    assert_finished_and_finite(summary, res)
    gas_problems = [p for p in positivity_problems(res) if not p.startswith("wall pressure")]
    assert not gas_problems, gas_problems
    assert_impermeable(res, scenario)
    assert_ordered(res)
    # the heavy piston keeps its speed to 0.1 %: the gas's 4.7 N barely act on its 10 kg
    assert_bounded(res, -U * END * 1.001, 0.0)
    assert res["interface/displacement"][-1] == pytest.approx(-U * END, rel=1e-3)


def test_near_vacuum_is_reached(vacuum):
    """The exact star density is 2.2 % of the initial; SPH smears the rarefaction tail over ~h."""
    _, res, _ = vacuum
    exact = solve_riemann((1.0, -U, 1e5), (1.0, U, 1e5))
    assert exact.rho_star_left == pytest.approx(0.0219, abs=1e-4)
    assert res["diagnostics/fluid/min_density"].min() < 0.05


@pytest.mark.xfail(
    strict=True,
    reason="the 300-particle gas cannot follow a piston withdrawn at 2.67 c: a "
    "vacuum gap (up to 1.7 h) opens and the wall pressure (the ghosts' "
    "push) is exactly 0 at 2e-5..4e-5 s, not positive (no longer negative)",
)
def test_near_vacuum_wall_pressure_is_positive(vacuum):
    _, res, _ = vacuum
    assert np.all(res["interface/pressure"] > 0)


@pytest.mark.xfail(
    strict=True,
    reason="impulsive start: the SPH wall force falls from 1e5 Pa to ~0 inside the "
    "first 1e-5 s step, which the master samples at its ends only: nearly all "
    "of the wall-work mismatch (0.62 of the gross wall work, docs/measurements/hard.md) "
    "is that step",
)
def test_near_vacuum_closes_the_energy_balance(vacuum):
    summary, _, _ = vacuum
    problems = balance_problems(summary, "implicit")
    assert not problems, "; ".join(problems)
