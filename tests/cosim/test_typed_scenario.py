"""The resolved scenario is a set of frozen values, and two sources of one quantity must agree."""

import dataclasses

import pytest
from cosim_testing import SEED, seed

import fluid
from cosim.coupled import Transform
from cosim.errors import ScenarioError
from cosim.plan import build_plan
from cosim.scenario import parse_yaml, resolve_data
from cosim.scenario.fluid_options import OPTIONS, SCENARIO_OPTIONS
from cosim.stability import added_mass, initial_gas_energy

FORCE, WALL, VELOCITY = (f"connections[{i}]" for i in range(3))


def connections(force=(-0.01, 1000.0), wall=(1.0, 0.0), velocity=(1.0, 0.0)) -> str:
    """A ``--set`` of the seed's three connections (piston at the left end, A = 0.01, p_amb = 1e5)."""
    (ff, fo), (wf, wo), (vf, vo) = force, wall, velocity
    return (
        "connections=[{from: fluid.wall_pressure, to: structure.force, factor: %r, offset: %r}, "
        "{from: structure.displacement, to: fluid.wall_displacement, factor: %r, offset: %r}, "
        "{from: structure.velocity, to: fluid.wall_velocity, factor: %r, offset: %r}]" % (ff, fo, wf, wo, vf, vo)
    )


def problems_of(*overrides):
    with pytest.raises(ScenarioError) as info:
        resolve_data(parse_yaml(SEED.read_text()), list(overrides))
    return info.value.problems


def test_a_force_connection_contradicting_the_piston_area_is_refused_before_any_plan():
    # A = 0.02 in the connection, 0.01 in piston.area: the guard would otherwise quote the wrong one
    assert problems_of(connections(force=(-0.02, 2000.0))) == [
        f"{FORCE}.factor: -0.02 contradicts piston.area = 0.01; allowed: -0.01 (-1 x piston.area: the gas at the "
        "left end pushes the piston away from itself); give the area once, in piston.area"
    ]
    assert problems_of(connections(force=(-0.01, 500.0))) == [
        f"{FORCE}.offset: 500.0 contradicts piston.ambient_pressure = 100000.0; allowed: 1000.0 (-factor x "
        "piston.ambient_pressure); give the ambient pressure once, in piston.ambient_pressure"
    ]


def test_a_structure_whose_axis_points_the_other_way_is_one_consistent_set_of_connections():
    flipped = seed(connections(force=(0.01, -1000.0), wall=(-1.0, 0.0), velocity=(-1.0, 0.0)))
    assert flipped.interface.force == Transform(0.01, -1000.0)
    assert flipped.interface.wall_displacement == Transform(-1.0, 0.0)
    assert flipped.interface.area == 0.01 and flipped.interface.ambient_force == -1000.0
    assert problems_of(connections(force=(-0.01, 1000.0), wall=(-1.0, 0.0), velocity=(-1.0, 0.0)))[0].startswith(
        f"{FORCE}.factor: -0.01 contradicts piston.area = 0.01; allowed: 0.01 (-1 x fluid.wall_displacement factor "
        "-1.0 x piston.area"
    )


def test_the_wall_velocity_follows_the_wall_displacement():
    assert problems_of(connections(velocity=(2.0, 0.0))) == [
        f"{VELOCITY}.factor: 2.0 contradicts the fluid.wall_displacement factor 1.0; allowed: 1.0 (the wall's "
        "velocity is the rate of its displacement)"
    ]
    assert problems_of(connections(velocity=(1.0, 0.5))) == [
        f"{VELOCITY}.offset: 0.5; allowed: 0.0 (the wall's velocity is the rate of its displacement)"
    ]
    assert problems_of(connections(wall=(0.0, 0.0), velocity=(0.0, 0.0)))[0].startswith(
        f"{WALL}.factor: 0.0 leaves the gas's wall fixed; allowed: a non-zero factor"
    )


def test_a_displaced_start_keeps_its_offset():
    shifted = seed(connections(wall=(1.0, -0.01)))
    assert shifted.interface.wall_displacement == Transform(1.0, -0.01)


def test_the_typed_values_are_frozen_and_share_nothing_with_the_mapping():
    scenario = seed()
    with pytest.raises(dataclasses.FrozenInstanceError):
        scenario.timing.H = 1.0
    with pytest.raises(TypeError):
        scenario.structure.parameters["mass"] = 1.0
    with pytest.raises(TypeError):
        scenario.data["coupling"]["step"] = 1.0
    plain = scenario.mapping()
    plain["coupling"]["step"] = 1.0
    assert scenario.timing.H == 1e-5 and scenario.data["coupling"]["step"] == 1e-5


def test_one_source_per_quantity_downstream():
    scenario = seed("piston.area=0.02")  # the default connections follow the piston
    assert scenario.interface.force == Transform(-0.02, 2000.0)
    e_0 = initial_gas_energy(scenario)
    assert e_0 == pytest.approx(0.02 * (1e5 / 0.4 * 0.5 + 1e6 / 0.4 * 0.5))
    figures = added_mass(scenario, mass=0.5)
    assert figures.area == 0.02 and figures.step == scenario.timing.H == 1e-5
    assert figures.density == scenario.fluid.region_at("left").rho == 1.0


def test_the_plan_reads_the_typed_values():
    scenario = seed("coupling.step=2e-5", "output.snapshot_times=[1.0e-3]")
    plan = build_plan(scenario, build=False)
    plan.close()
    assert plan.n_steps == scenario.timing.n_steps == 1500
    assert plan.fluid.parameters["config"] == scenario.fluid.config_json
    assert plan.fluid.parameters["snapshot_times"] == "0.001"
    assert plan.structure_mass == 0.5  # the builtin FMU's start value: the scenario sets no mass


def test_the_scenario_fluid_options_are_the_fluid_packages_declarations():
    declared = {param.name: param for param in fluid.config.OPTIONS}
    for name in SCENARIO_OPTIONS:
        param, node = declared[name], OPTIONS[name]
        assert (node.kind, node.default, node.low, node.high, node.choices, node.doc) == (
            param.kind,
            param.default,
            param.low,
            param.high,
            param.choices,
            param.doc,
        )
    for param in fluid.config.OPTIONS:  # every default is allowed by its own declaration
        assert param.check(param.default, "") == param.default
    assert problems_of("fluid.courant=1.5") == ["fluid.courant: 1.5 is out of range; allowed: a number > 0 and <= 1"]
