"""Stiff spring (scenarios/hard/stiff_spring.yaml): structural period = 4 coupling steps.

The HHT-alpha structure is unconditionally stable, so the question is the coupling's: implicit
coupling closes the energy balance; explicit staggering stays stable (its coupling error at
omega H = pi/2 is large, docs/measurements/hard.md has the figures).
"""

import pytest
from hard_support import (
    assert_bounded,
    assert_energy_balance,
    assert_finished_and_finite,
    assert_impermeable,
    assert_ordered,
    assert_positive,
    run_case,
)

pytestmark = pytest.mark.slow  # a hard case runs the project's FMUs for seconds

AMPLITUDE = 1.5708 / (2 * 3.141592653589793 / 4e-5)  # v0 / omega = 10 um: the gas only takes energy out


@pytest.mark.parametrize("strategy", ["implicit", "serial_staggered"])
def test_stiff_spring_is_stable_positive_impermeable_and_bounded(tmp_path, strategy):
    summary, res, scenario = run_case("stiff_spring", tmp_path, f"coupling.strategy={strategy}")
    assert_finished_and_finite(summary, res)
    assert_positive(res)
    assert_impermeable(res, scenario)
    assert_ordered(res)
    assert_bounded(res, -AMPLITUDE * 1.001, AMPLITUDE * 1.001)
    if strategy == "implicit":
        assert_energy_balance(summary, strategy)
        assert summary.extras["strategy"]["flagged_steps"] == 0


def test_stiff_spring_period_is_four_steps():
    from hard_support import HARD

    from cosim.scenario import load_scenario

    data = load_scenario(HARD / "stiff_spring.yaml").data
    m, k = data["structure"]["parameters"]["mass"], data["structure"]["effects"]["spring"]["stiffness"]
    assert 2 * 3.141592653589793 * (m / k) ** 0.5 == pytest.approx(4 * data["coupling"]["step"], rel=1e-4)
