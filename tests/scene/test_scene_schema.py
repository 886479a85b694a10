"""A scene names its effects: what is missing, unknown or contradictory is one readable line."""

import pytest
from scene_testing import RIGID, SEED

import fluid
from cosim.errors import ScenarioError
from cosim.scenario import load_scenario, parse_yaml, resolve_data
from cosim.scene import COUPLING_MODES, STRUCTURE_EFFECTS


def seed_data():
    return parse_yaml(SEED.read_text())


def problems_of(data, overrides=()):
    with pytest.raises(ScenarioError) as info:
        resolve_data(data, overrides)
    return info.value.problems


@pytest.mark.parametrize("side", ["fluid", "structure"])
def test_an_effect_map_left_out_lists_the_effects_that_exist(side):
    data = seed_data()
    del data[side]["effects"]
    (problem,) = problems_of(data)
    available = fluid.EFFECTS if side == "fluid" else STRUCTURE_EFFECTS
    assert problem.startswith(
        f"{side}.effects: missing; a scene names the effects it computes, an effect not named is "
        f"not computed. Available: {', '.join(available)}; e.g. {{"
    )
    assert problem.endswith("or {} for none")


def test_an_empty_effect_map_computes_nothing_and_is_allowed():
    scenario = load_scenario(SEED, ["fluid.effects={}", "structure.effects={}"])
    assert scenario.fluid.effects == {} and scenario.structure.effects == {}
    assert all(row.value == 0.0 and not row.named for row in scenario.structure.parameter_roles)


@pytest.mark.parametrize(
    "side, typo, nearest",
    [
        ("fluid", "heat_conductoin", "heat_conduction"),
        ("fluid", "body_forces", "body_force"),
        ("structure", "dampnig", "damping"),
        ("structure", "springs", "spring"),
    ],
)
def test_an_unknown_effect_suggests_the_nearest_and_lists_what_exists(side, typo, nearest):
    (problem,) = problems_of(seed_data(), [f"{side}.effects.{typo}=true"])
    names = list(fluid.EFFECTS) if side == "fluid" else list(STRUCTURE_EFFECTS)
    assert problem == (
        f"{side}.effects.{typo}: unknown key (value True); did you mean {nearest!r}? allowed keys: {', '.join(names)}"
    )


@pytest.mark.parametrize("name", sorted(STRUCTURE_EFFECTS))
def test_a_structure_effect_without_its_parameters_names_each_one_needed(name):
    cls = STRUCTURE_EFFECTS[name]
    needed = [key for key, node in cls.options.items() if node.default is not None and repr(node.default) == "REQUIRED"]
    assert needed  # every structure effect has a value no default can stand for
    problems = problems_of(seed_data(), [f"structure.effects.{name}={{}}"])
    assert problems == [
        f"structure.effects.{name}.{key}: missing; expected {cls.options[key].allowed()}" for key in needed
    ]


@pytest.mark.parametrize("name", sorted(fluid.EFFECTS))
def test_every_fluid_effect_is_named_with_its_parameters_and_their_defaults(name):
    scenario = load_scenario(SEED, [f"fluid.effects.{name}=true"])
    assert scenario.fluid.effects[name] == {p.name: p.default for p in fluid.EFFECTS[name].PARAMS}
    assert scenario.fluid.config()["effects"][name] == scenario.fluid.effects[name]
    (problem,) = problems_of(seed_data(), [f"fluid.effects.{name}={{nope: 1}}"])
    assert problem.startswith(f"fluid.effects.{name}.nope: unknown key (value 1)")


def test_a_switched_off_effect_is_left_out_of_the_scene():
    on = load_scenario(SEED)
    off = load_scenario(SEED, ["fluid.effects.artificial_viscosity=false", "structure.effects.damping=false"])
    assert set(on.fluid.effects) - set(off.fluid.effects) == {"artificial_viscosity"}
    assert set(on.structure.effects) - set(off.structure.effects) == {"damping"}


def test_a_value_named_twice_must_agree():
    assert load_scenario(SEED, ["structure.parameters.damping=0.01"])  # the same value twice is harmless
    assert problems_of(seed_data(), ["structure.parameters.stiffness=2.0e5"]) == [
        "structure.parameters.stiffness: 200000.0 contradicts structure.effects.spring (stiffness = 100000.0); name it "
        "once, in structure.effects.spring"
    ]
    assert problems_of(seed_data(), ["structure.effects.damping=false", "structure.parameters.damping=0.01"]) == [
        "structure.parameters.damping: 0.01 contradicts damping not named in structure.effects (damping = 0.0); name "
        "it once, in structure.effects.damping"
    ]


def test_parameter_names_belong_to_foreign_fmus():
    (problem,) = problems_of(seed_data(), ["structure.parameter_names.damping=d"])
    assert problem.startswith("structure.parameter_names: {'damping': 'd'} given for the builtin FMU")
    foreign = [
        "structure.fmu=other.fmu",
        "structure.variables={force: F, displacement: s, velocity: v}",
        "structure.parameter_names={damping: d}",
    ]
    assert problems_of(seed_data(), [*foreign, "structure.parameters.d=0.5"]) == [
        "structure.parameters.d: 0.5 contradicts structure.effects.damping (damping = 0.01); name it once, in "
        "structure.effects.damping"
    ]
    # a role the foreign FMU does not map leaves its own parameter alone
    assert resolve_data(seed_data(), [*foreign, "structure.parameters.k=5.0"])


@pytest.mark.parametrize("mode", sorted(COUPLING_MODES))
def test_every_coupling_mode_resolves_on_the_piston_scene(mode):
    scenario = load_scenario(SEED, [f"coupling.mode={mode}"])
    chosen = scenario.coupling.mode
    assert chosen is COUPLING_MODES[mode] and chosen.__doc__ and chosen.summary
    assert scenario.uses_structure == (mode != "none")
    assert scenario.coupling.strategy == ("fluid_only" if mode == "none" else "serial_staggered")
    assert scenario.fluid.config()["left_wall"] == ("fixed" if mode == "none" else "moving")


def test_coupling_mode_defaults_follow_the_tube_ends_and_a_rigid_tube_cannot_couple():
    assert load_scenario(SEED, []).coupling.mode.name == "two_way"
    data = parse_yaml(RIGID.read_text())
    del data["coupling"]["mode"]
    assert resolve_data(data).coupling.mode.name == "none"
    assert problems_of(parse_yaml(RIGID.read_text()), ["coupling.mode=one_way"]) == [
        "coupling.mode: 'one_way' couples a structure but no tube end is a piston; allowed: 'none' (or make an end "
        "'piston')"
    ]
    assert problems_of(seed_data(), ["coupling.mode=sideways"])[0].startswith(
        "coupling.mode: 'sideways' is not allowed; allowed: one of 'two_way', 'one_way', 'none'"
    )


def test_a_piston_scene_without_coupling_needs_no_structure_section():
    data = seed_data()
    del data["structure"]
    del data["piston"]
    data["coupling"] = {"mode": "none", "step": 1.0e-5}
    resolved = resolve_data(data)
    assert not resolved.uses_structure and resolved.fluid.piston_end == "left" and resolved.interface is None
    assert resolved.fluid.config()["left_wall"] == "fixed"  # the piston held: a rigid wall


def test_resolved_scene_round_trips():
    seed = load_scenario(SEED, ["coupling.mode=one_way", "fluid.effects.heat_conduction={alpha: 0.5}"])
    again = resolve_data(parse_yaml(seed.to_yaml()))
    assert again.data == seed.data
