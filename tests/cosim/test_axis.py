"""structure.orientation and structure.rest_position: the three connections of a structure whose
axis points the other way, or whose displacement is an absolute position, from two keys."""

import pytest
from cosim_testing import seed

from cosim.coupled import Transform
from cosim.errors import ScenarioError

FOREIGN = (
    "structure.fmu=other.fmu",
    "structure.parameters={}",
    "structure.variables={force: u, displacement: y, velocity: dy, acceleration: null}",
)


def connections(scenario):
    interface = scenario.interface
    return interface.force, interface.wall_displacement, interface.wall_velocity


@pytest.mark.parametrize("end, sign", [("left", -1.0), ("right", 1.0)])
def test_against_x_flips_displacement_velocity_and_force(end, sign):
    piston_right = ("fluid.left=fixed", "fluid.right=piston") if end == "right" else ()
    along = seed(*FOREIGN, *piston_right)
    against = seed(*FOREIGN, *piston_right, "structure.orientation=against_x")
    area, p_amb = 0.01, 1.0e5
    assert connections(along) == (
        Transform(sign * area, -sign * area * p_amb),
        Transform(1.0, 0.0),
        Transform(1.0, 0.0),
    )
    assert connections(against) == (
        Transform(-sign * area, sign * area * p_amb),
        Transform(-1.0, 0.0),
        Transform(-1.0, 0.0),
    )
    assert along.structure.orientation == "along_x" and against.structure.orientation == "against_x"
    # the work the gas's net force (along x: sign (p - p_amb) A) does on the wall moving by a dq is
    # the work the structure receives, force(p) dq, on either axis
    for scenario in (along, against):
        force, wall, _ = connections(scenario)
        dq = 1e-3  # the structure's own displacement increment
        assert force(2e5) * dq == pytest.approx(sign * (2e5 - p_amb) * area * wall(dq), rel=1e-12)


def test_a_rest_position_offsets_the_wall_and_is_read_back_from_connections():
    flipped = seed(*FOREIGN, "structure.orientation=against_x", "structure.rest_position=0.25")
    force, wall, velocity = connections(flipped)
    assert wall == Transform(-1.0, 0.25) and wall(0.25) == 0.0 and velocity == Transform(-1.0, 0.0)
    assert force == Transform(0.01, -1000.0)
    # the same three connections written by hand state the same axis and rest position
    by_hand = seed(
        *FOREIGN,
        "connections=[{from: fluid.wall_pressure, to: structure.force, factor: 0.01, "
        "offset: -1000.0}, {from: structure.displacement, to: fluid.wall_displacement, factor: -1.0, "
        "offset: 0.25}, {from: structure.velocity, to: fluid.wall_velocity, factor: -1.0}]",
    )
    assert by_hand.data["connections"] == flipped.data["connections"]
    assert (by_hand.structure.orientation, by_hand.structure.rest_position) == ("against_x", 0.25)
    # the resolved record resolves to itself
    assert seed(*FOREIGN, "structure.orientation=against_x", "structure.rest_position=0.25").data == flipped.data


def test_an_axis_stated_twice_must_agree():
    with pytest.raises(ScenarioError) as info:
        seed(
            *FOREIGN,
            "structure.orientation=along_x",
            "connections=[{from: fluid.wall_pressure, to: structure.force, factor: 0.01, offset: -1000.0}, "
            "{from: structure.displacement, to: fluid.wall_displacement, factor: -1.0}, "
            "{from: structure.velocity, to: fluid.wall_velocity, factor: -1.0}]",
        )
    assert info.value.problems == [
        "structure.orientation: 'along_x' contradicts the fluid.wall_displacement connection's factor -1.0 "
        "(against_x); allowed: 'against_x', or connections with the factor's sign flipped (state the axis once: "
        "leave one out)"
    ]


def test_the_builtin_structures_spring_is_relaxed_at_zero():
    with pytest.raises(ScenarioError) as info:
        seed("structure.rest_position=0.1")
    assert info.value.problems == [
        "structure.rest_position: 0.1; allowed: 0.0 (the builtin FMU's spring is relaxed "
        "at displacement 0; to start it displaced, see structure.parameters.x0)"
    ]
    with pytest.raises(
        ScenarioError, match="structure.orientation: 'sideways' is not allowed; allowed: one of 'along_x', 'against_x'"
    ):
        seed("structure.orientation=sideways")
