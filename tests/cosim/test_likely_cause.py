"""The remedy a divergence message or warning suggests leaves out what the run already uses."""

import pytest
from cosim_testing import seed

from cosim.stability import AddedMass, likely_cause

SMALL = AddedMass(density=1.0, sound_speed=374.2, area=0.01, step=1e-5, mass=10.0)  # ratio 3.7e-6
LARGE = AddedMass(density=1.0, sound_speed=374.2, area=0.01, step=1e-5, mass=3.742e-6)  # ratio 10


@pytest.mark.parametrize(
    "coupling, present, absent",
    [
        (
            ("coupling.strategy=serial_staggered", "coupling.predictor=none"),
            ["coupling.predictor: second_order", "a smaller coupling.step", "coupling.strategy: implicit"],
            [],
        ),
        (
            ("coupling.strategy=serial_staggered", "coupling.predictor=second_order"),
            ["a smaller coupling.step, or coupling.strategy: implicit"],
            ["coupling.predictor"],
        ),
        (
            ("coupling.strategy=implicit", "coupling.predictor=second_order"),
            ["use a smaller coupling.step."],
            ["coupling.predictor", "coupling.strategy: implicit"],
        ),
    ],
)
def test_small_ratio_remedies_are_the_ones_not_in_use(coupling, present, absent):
    text = likely_cause(SMALL, seed(*coupling).coupling)
    assert text.startswith(" Added mass is an unlikely cause: rho c A H / m = 3.74e-06")
    for part in present:
        assert part in text
    for part in absent:
        assert part not in text


def test_large_ratio_names_the_added_mass_instability_unless_already_implicit():
    parallel = seed("coupling.strategy=parallel").coupling
    assert "added-mass instability of explicit staggering" in likely_cause(LARGE, parallel)
    implicit = likely_cause(LARGE, seed("coupling.strategy=implicit").coupling)
    assert "explicit staggering" not in implicit and "check the iterations" in implicit
