"""Scenario schema: every kind of mistake gives one line naming key path, value and what is allowed."""

from pathlib import Path

import pytest
import yaml

from cosim.coupled import Transform
from cosim.errors import ScenarioError
from cosim.scenario import load_scenario, parse_yaml, resolve_data, scenario_hash
from cosim.strategies import STRATEGIES

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "scenarios" / "seed_piston.yaml"
RIGID = ROOT / "scenarios" / "shock_tube_rigid.yaml"


def seed_data():
    return parse_yaml(SEED.read_text())


def problems_of(data, overrides=()):
    with pytest.raises(ScenarioError) as info:
        resolve_data(data, overrides)
    return info.value.problems


def test_shipped_scenarios_resolve():
    seed = load_scenario(SEED)
    assert seed.fluid.n_particles == 500 and seed.timing.n_steps == 3000
    assert seed.data["connections"][0] == {
        "from": "fluid.wall_pressure",
        "to": "structure.force",
        "factor": -0.01,
        "offset": 1000.0,
    }
    assert seed.interface.force == Transform(-0.01, 1000.0) and seed.interface.ambient_force == 1000.0
    rigid = load_scenario(RIGID)
    assert rigid.structure is None and rigid.interface is None and rigid.coupling.strategy == "fluid_only"


def test_resolved_scenario_round_trips_through_yaml_and_hash():
    seed = load_scenario(SEED)
    again = resolve_data(parse_yaml(seed.to_yaml()))
    assert again.data == seed.data
    assert scenario_hash(again.mapping()) == seed.digest
    assert resolve_data(seed.mapping()).digest == seed.digest  # a resolved mapping resolves to itself
    changed = load_scenario(SEED, ["coupling.step=2e-5"])
    assert changed.digest != seed.digest


def test_unknown_key_suggests_nearest_name():
    data = seed_data()
    data["fluid"]["n_particle"] = data["fluid"].pop("n_particles")
    problems = problems_of(data)
    assert any(
        p.startswith("fluid.n_particle: unknown key (value 500); did you mean 'n_particles'?") for p in problems
    ), problems
    assert any(p.startswith("fluid.n_particles: missing") for p in problems)


def test_all_problems_reported_at_once():
    data = seed_data()
    data["fluid"]["gamma"] = 0.9  # out of range
    data["fluid"]["n_particles"] = "many"  # wrong type
    data["coupling"]["strategy"] = "serial_stagered"  # not in the registry
    data["structure"]["fmu"] = 3  # wrong type
    problems = problems_of(data)
    text = "\n".join(problems)
    assert "fluid.gamma: 0.9 is out of range; allowed: a number > 1" in text
    assert "fluid.n_particles: 'many' is str, expected an integer >= 2" in text
    assert "coupling.strategy: 'serial_stagered' is not allowed" in text and "did you mean 'serial_staggered'" in text
    assert "structure.fmu: 3 is int, expected a string" in text
    assert len(problems) == 4, problems


def test_region_gap_overlap_and_coverage():
    data = seed_data()
    data["fluid"]["regions"][1]["x_start"] = 0.6
    problems = problems_of(data)
    assert problems == [
        "fluid.regions[1].x_start: 0.6 leaves a gap; allowed: 0.5 (the end of the previous region or tube.x_left)"
    ]
    data = seed_data()
    data["fluid"]["regions"][1]["x_end"] = 0.9
    assert problems_of(data) == ["fluid.regions[1].x_end: 0.9 does not reach the tube end; allowed: tube.x_right = 1.0"]


def test_negative_density_and_quoted_number():
    data = seed_data()
    data["fluid"]["regions"][0]["rho"] = -1
    data["piston"]["area"] = "0.01"
    problems = problems_of(data)
    assert "fluid.regions[0].rho: -1.0 is out of range; allowed: a number > 0" in problems
    assert any(p.startswith("piston.area: '0.01' is str") and "without quotes" in p for p in problems)


def test_piston_needs_structure_and_rigid_rejects_it():
    data = seed_data()
    del data["structure"]
    assert problems_of(data) == [
        "structure: missing; fluid.left is 'piston', so a structure section is needed (or make fluid.left 'fixed')"
    ]
    data = seed_data()
    data["fluid"]["left"] = "fixed"
    problems = problems_of(data)
    assert any(p.startswith("structure: given but neither") for p in problems)
    assert any(p.startswith("coupling.strategy: 'serial_staggered' couples a structure") for p in problems)


def test_step_must_divide_the_run():
    problems = problems_of(seed_data(), ["coupling.step=7e-6"])
    assert len(problems) == 1 and problems[0].startswith("coupling.step: 7e-06 does not divide")
    assert "allowed: e.g." in problems[0]


def test_snapshot_outside_run():
    problems = problems_of(seed_data(), ["output.snapshot_times=[0.5]"])
    assert problems == ["output.snapshot_times[0]: 0.5 is outside the run; allowed: 0.0 ... 0.03"]


def test_exponent_without_dot_or_sign_is_a_number():
    # plain PyYAML (YAML 1.1) reads both of these as strings; scenario files must not
    assert yaml.safe_load("x: 1.0e5")["x"] == "1.0e5"
    assert parse_yaml("a: 1.0e5\nb: 1e-5\nc: -2E3\nd: 1.5") == {"a": 1e5, "b": 1e-5, "c": -2e3, "d": 1.5}


def test_duplicate_keys_reported_with_lines():
    with pytest.raises(ScenarioError) as info:
        parse_yaml("end_time: 1.0\nfluid: {}\nend_time: 2.0\n")
    assert info.value.problems == ["end_time: duplicate key (lines 1 and 3); the later value would silently win"]


def test_overrides_use_yaml_scalar_rules_and_paths():
    seed = load_scenario(
        SEED,
        [
            "coupling.step=2e-5",
            "fluid.regions[1].rho=8",
            "fluid.n_particles=1000",
            "fluid.effects.artificial_viscosity=false",
            "coupling.predictor=none",
        ],
    )
    assert seed.timing.H == 2e-5 and isinstance(seed.timing.H, float) and seed.timing.n_steps == 1500
    assert seed.fluid.regions[1].rho == 8.0
    assert seed.fluid.n_particles == 1000
    assert "artificial_viscosity" not in seed.fluid.effects
    with pytest.raises(ScenarioError, match="expected KEY.PATH=VALUE"):
        load_scenario(SEED, ["coupling.step"])
    with pytest.raises(ScenarioError, match=r"no item \[5\]"):
        load_scenario(SEED, ["fluid.regions[5].rho=1"])


@pytest.mark.parametrize(
    "key, value",
    [
        ("fluid.effects.variable_smoothing_length", "null"),  # a Toggle: null is off
        ("fluid.effects.variable_smoothing_length", "~"),
        ("coupling.guard.max_interface_energy", "null"),  # a nullable number: null disables the test
        ("coupling.guard.max_pressure", "null"),
    ],
)
def test_null_means_the_same_with_set_as_in_a_file(key, value):
    section, _, leaf = key.rpartition(".")
    in_file = seed_data()
    node = in_file
    for part in section.split("."):
        node = node.setdefault(part, {})
    node[leaf] = None
    from_file = resolve_data(in_file)
    from_set = load_scenario(SEED, [f"{key}={value}"])
    assert from_set.data == from_file.data
    resolved = from_set.data
    for part in section.split("."):
        resolved = resolved[part]
    assert resolved.get(leaf) is None  # off (left out) or disabled, never an empty mapping


def test_set_to_an_empty_mapping_still_switches_an_effect_on():
    on = load_scenario(SEED, ["fluid.effects.physical_viscosity={}"])
    assert "physical_viscosity" in on.fluid.effects


def test_wall_motion_is_a_coupling_key_defaulting_to_hermite():
    from cosim.plan import build_plan

    assert load_scenario(SEED).coupling.wall_motion == "hermite"
    linear = load_scenario(SEED, ["coupling.wall_motion=linear"])
    assert build_plan(linear, build=False).fluid.parameters["wall_motion"] == "linear"
    assert build_plan(load_scenario(SEED), build=False).fluid.parameters["wall_motion"] == "hermite"
    assert problems_of(seed_data(), ["coupling.wall_motion=cubic"]) == [
        "coupling.wall_motion: 'cubic' is not allowed; allowed: one of 'hermite', 'linear'"
    ]


def test_strategy_options_follow_the_strategy():
    seed = load_scenario(SEED, ["coupling.strategy=subcycled", "coupling.fluid_substeps=4"])
    assert seed.coupling.options == {"predictor": "second_order", "fluid_substeps": 4, "structure_substeps": 1}
    problems = problems_of(seed_data(), ["coupling.fluid_substeps=4"])
    assert problems[0].startswith("coupling.fluid_substeps: unknown key (value 4)")
    assert "predictor" in problems[0]


def test_effect_missing_required_parameter_and_unknown_effect():
    problems = problems_of(
        seed_data(),
        [
            "fluid.effects.artificial_viscosity.a=-1",
            "fluid.effects.heat=true",
            "fluid.effects.wall_repulsion={n1: 12, m: 3}",
        ],
    )
    assert "fluid.effects.artificial_viscosity.a: -1.0 is out of range; allowed: a number >= 0" in problems
    assert any(p.startswith("fluid.effects.wall_repulsion.m: unknown key (value 3)") for p in problems)
    assert any(p.startswith("fluid.effects.heat: unknown key") and "artificial_viscosity" in p for p in problems)


def test_fluid_schema_is_derived_from_the_fluid_registries():
    import fluid
    from cosim.scenario.schema import FLUID

    assert set(FLUID.fields["effects"].fields) == set(fluid.EFFECTS)
    assert FLUID.fields["kernel"].choices == tuple(fluid.KERNELS)
    seed = load_scenario(SEED, ["fluid.effects.physical_viscosity=true"])
    assert seed.fluid.effects["physical_viscosity"] == {"mu": fluid.EFFECTS["physical_viscosity"].PARAMS[0].default}


def test_builtin_structure_force_interpolation_follows_input_hold():
    seed = load_scenario(SEED)
    assert seed.structure.parameters["force_interpolation"] == "linear" and seed.structure.input_hold == "linear"
    held = load_scenario(SEED, ["structure.input_hold=constant"])
    assert held.structure.parameters["force_interpolation"] == "hold" and held.structure.input_hold == "constant"
    problems = problems_of(
        seed_data(), ["structure.input_hold=linear", "structure.parameters.force_interpolation=hold"]
    )
    assert problems == ["structure.input_hold: 'linear' contradicts parameters.force_interpolation = 'hold'"]


def test_foreign_fmu_needs_its_variable_names():
    problems = problems_of(seed_data(), ["structure.fmu=other.fmu"])
    assert (
        "structure.variables.force: missing; a foreign FMU needs the name of its variable for the role 'force'"
        in problems
    )
    ok = resolve_data(
        seed_data(),
        ["structure.fmu=other.fmu", "structure.variables={force: F, displacement: s, velocity: v, acceleration: a}"],
    )
    # how a foreign FMU sees its force depends on the flags it declares: cosim.plan decides
    assert ok.structure.input_hold is None and "input_hold" not in ok.data["structure"]
    assert ok.structure.variables["displacement"] == "s"
    assert ok.structure.path.is_absolute() and ok.structure.path.name == "other.fmu"


@pytest.mark.parametrize(
    "key",
    [
        "structure.variables.force",
        "structure.energies.kinetic",
        "structure.parameter_names.stiffness",
        "structure.parameter_names.mass",
    ],
)
def test_an_fmu_name_may_not_be_empty(key):
    overrides = ["structure.fmu=other.fmu", "structure.variables={force: F, displacement: s, velocity: v}", f'{key}=""']
    assert f"{key}: an empty name is not allowed; allowed: a non-empty string" in problems_of(seed_data(), overrides)


def test_connections_must_feed_every_input_once():
    data = seed_data()
    data["connections"] = [{"from": "structure.velocity", "to": "structure.force"}]
    problems = problems_of(data)
    assert (
        "connections[0].from: 'structure.velocity' cannot feed 'structure.force'; allowed: "
        "fluid.wall_pressure" in problems
    )
    assert sum(p.startswith("connections: nothing feeds") for p in problems) == 2


@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_every_strategy_has_documented_options(name):
    cls = STRATEGIES[name]
    assert cls.summary and cls.__doc__
    for key, spec in cls.options.items():
        assert spec.doc, f"{name}.{key} has no doc"
    strategy = cls()
    for key, spec in cls.options.items():
        assert getattr(strategy, key) == spec.default
