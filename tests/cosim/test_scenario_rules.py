"""Boundary rules of the scenario and of Aitken's relaxation, each pinned on both sides of its edge.

Each test fails when its rule is broken: a piston allowed at both ends, the Courant factor's upper
bound made exclusive (or dropped), the region-edge tolerance made exact or loose, Aitken's factor
left unclipped above ``relaxation_max`` (or below ``relaxation_min``).
"""

import math

import numpy as np
import pytest
from cosim_testing import SEED

import fluid
from cosim.acceleration import ACCELERATIONS
from cosim.errors import ScenarioError
from cosim.scenario import parse_yaml, resolve_data


def seed_data():
    return parse_yaml(SEED.read_text())


def problems_of(data):
    with pytest.raises(ScenarioError) as info:
        resolve_data(data)
    return info.value.problems


def fluid_config_of(data) -> fluid.FluidConfig:
    """The configuration the fluid FMU would receive for this scenario."""
    return fluid.FluidConfig.from_mapping(resolve_data(data).fluid.config())


# --- one piston ---------------------------------------------------------------------------------
def test_a_piston_at_both_ends_is_refused_and_at_either_end_accepted():
    data = seed_data()
    data["fluid"]["right"] = "piston"
    assert problems_of(data) == ["fluid.right: 'piston' at both ends; allowed: one piston (the other end 'fixed')"]
    for piston, fixed in (("left", "right"), ("right", "left")):
        data = seed_data()
        data["fluid"][piston], data["fluid"][fixed] = "piston", "fixed"
        config = fluid_config_of(data)
        assert (getattr(config, f"{piston}_wall"), getattr(config, f"{fixed}_wall")) == ("moving", "fixed")


# --- the Courant factor: (0, 1] -----------------------------------------------------------------
# 1e-3 stands for "small but positive": far smaller factors are refused by another rule (the
# coupling step would need more than fluid.max_substeps CFL steps)
@pytest.mark.parametrize("value, allowed", [(1.0, True), (math.nextafter(1.0, 2.0), False), (1e-3, True), (0.0, False)])
def test_the_courant_factor_is_in_0_exclusive_to_1_inclusive(value, allowed):
    data = seed_data()
    data["fluid"]["courant"] = value
    if allowed:
        assert fluid_config_of(data).courant == value
        assert fluid.FluidConfig.from_mapping(dict(fluid_config_of(data).to_mapping(), courant=value)).courant == value
    else:
        assert problems_of(data) == [f"fluid.courant: {value!r} is out of range; allowed: a number > 0 and <= 1"]
        with pytest.raises(fluid.ConfigError, match=rf"courant = {value!r}: allowed is a number in \(0\.0, 1\.0\]"):
            fluid.FluidConfig.from_mapping(dict(fluid_config_of(seed_data()).to_mapping(), courant=value))


# --- region edges meet within 1e-12 of the tube length ------------------------------------------
TOLERANCE = 1e-12  # of the seed tube's length, 1 m


@pytest.mark.parametrize("offset", [0.9 * TOLERANCE, -0.9 * TOLERANCE])
def test_region_edges_within_the_tolerance_are_joined_exactly(offset):
    data = seed_data()
    data["fluid"]["regions"][1]["x_start"] = 0.5 + offset
    data["fluid"]["regions"][1]["x_end"] = 1.0 + offset  # the tube's end, within the tolerance too
    config = fluid_config_of(data)
    assert config.regions[1].x_start == config.regions[0].x_end == 0.5
    assert config.regions[1].x_end == 1.0


@pytest.mark.parametrize("offset, what", [(1.1 * TOLERANCE, "a gap"), (-1.1 * TOLERANCE, "an overlap")])
def test_region_edges_beyond_the_tolerance_are_refused(offset, what):
    data = seed_data()
    data["fluid"]["regions"][1]["x_start"] = 0.5 + offset
    assert problems_of(data) == [
        f"fluid.regions[1].x_start: {0.5 + offset!r} leaves {what}; allowed: 0.5 (the end "
        "of the previous region or tube.x_left)"
    ]
    data = seed_data()
    data["fluid"]["regions"][1]["x_end"] = 1.0 - 1.1 * TOLERANCE
    assert problems_of(data) == [
        f"fluid.regions[1].x_end: {1.0 - 1.1 * TOLERANCE!r} does not reach the tube end; allowed: tube.x_right = 1.0"
    ]


def test_decimal_round_off_at_an_edge_is_accepted():
    data = seed_data()
    data["fluid"]["regions"][0]["x_end"] = 0.1 + 0.2  # 0.30000000000000004
    data["fluid"]["regions"][1]["x_start"] = 0.3
    assert fluid_config_of(data).regions[1].x_start == fluid_config_of(data).regions[0].x_end


# --- particle shares: equal mass, whatever the scale of the densities --------------------------
def test_the_particle_shares_of_dense_regions_do_not_overflow():
    """n rho_i w_i / sum(rho w) overflowed to inf for rho near the float limit (a zero first CFL step
    and a ZeroDivisionError in the sub-step rule); the shares depend only on the density ratios."""
    from cosim.scenario.gas_rules import initial_cfl_step, region_shares

    data = seed_data()
    data["fluid"]["regions"][0]["rho"], data["fluid"]["regions"][1]["rho"] = 1e307, 1e308  # the seed's 1 : 10
    scaled = resolve_data(data)  # accepted: no error of the rules
    fluid_section = scaled.mapping()["fluid"]
    shares = region_shares(fluid_section)
    assert shares == pytest.approx([500 / 11, 5000 / 11], rel=1e-15)
    assert 0.0 < initial_cfl_step(fluid_section) < math.inf


# --- Aitken: the dynamic factor is clipped to [relaxation_min, relaxation_max] -----------------
def aitken_factors(a, **options):
    """Relaxation factors of the first two updates on the scalar map H(x) = a x + 1 from x = 0.

    After a first update with the initial factor, Aitken's secant estimate on a linear scalar
    map is exactly 1 / (1 - a) (the factor that lands on the fixed point 1 / (1 - a))."""
    acceleration = ACCELERATIONS["aitken"](first_iteration="initial", initial_relaxation=0.1, **options)
    acceleration.begin_step()
    x, factors, iterates = np.array([0.0]), [], []
    for _ in range(2):
        x = acceleration.update(x, a * x + 1.0)
        factors.append(acceleration.diagnostics()["relaxation"])
        iterates.append(float(x[0]))
    return factors, iterates


@pytest.mark.parametrize(
    "a, bounds, expected",
    [
        (0.8, {"relaxation_max": 2.0}, 2.0),  # secant 5.0, clipped to the upper bound
        (0.8, {"relaxation_max": 5.5}, 5.0),  # bound not reached: the secant factor itself
        (0.8, {"relaxation_max": None}, 5.0),  # no upper bound
        (1.8, {"relaxation_min": -1.0}, -1.0),  # secant -1.25, clipped to the lower bound
        (1.8, {"relaxation_min": None}, -1.25),
    ],
)
def test_aitken_clips_its_factor_to_the_bounds(a, bounds, expected):
    factors, iterates = aitken_factors(a, **bounds)
    assert factors[0] == 0.1
    assert factors[1] == pytest.approx(expected, rel=1e-12)
    x1 = iterates[0]
    assert iterates[1] == pytest.approx(x1 + expected * (a * x1 + 1.0 - x1), rel=1e-12)
    if math.isclose(expected, 1.0 / (1.0 - a)):
        assert iterates[1] == pytest.approx(1.0 / (1.0 - a), rel=1e-12)  # the secant lands on the fixed point
