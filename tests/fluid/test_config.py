"""Configuration as data, and bad input that names the parameter, the value and what is allowed."""

import json

import pytest

from fluid import DENSITY_MODELS, EFFECTS, INTEGRATORS, KERNELS, ConfigError, FluidConfig, GasRegion, describe_registry

REGIONS = [
    {"x_start": 0.0, "x_end": 0.5, "rho": 1.0, "u": 0.0, "p": 1e5},
    {"x_start": 0.5, "x_end": 1.0, "rho": 10.0, "u": 0.0, "p": 1e6},
]


def test_mapping_round_trip_through_json():
    config = FluidConfig.from_mapping(
        {
            "regions": REGIONS,
            "n_particles": 500,
            "left_wall": "moving",
            "effects": {"artificial_viscosity": {"a": 0.5}, "mirror_particles": {}},
        }
    )
    assert config.effects["artificial_viscosity"] == {"a": 0.5, "b": 1.0, "phi_factor": 0.1}
    again = FluidConfig.from_mapping(json.loads(json.dumps(config.to_mapping())))
    assert again == config


@pytest.mark.parametrize(
    "registry", [KERNELS, DENSITY_MODELS, EFFECTS, INTEGRATORS], ids=["kernels", "density", "effects", "integrators"]
)
def test_registries_describe_their_parameters_as_data(registry):
    description = describe_registry(registry)
    assert set(description) == set(registry)
    json.dumps(description)  # plain data
    for name, cls in registry.items():
        assert description[name]["doc"]
        defaults = {p.name: p.default for p in cls.PARAMS}
        for p in cls.PARAMS:  # every default is allowed by its own declaration
            assert p.check(defaults[p.name], name) == defaults[p.name]


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"n_particles": 1}, r"n_particles = 1: allowed is an integer in \[2, inf\)"),
        ({"n_particles": 2.5}, r"n_particles = 2.5"),
        ({"gamma": 1.0}, r"gamma = 1.0: allowed is a number in \(1.0, inf\)"),
        ({"courant": 0.0}, r"courant = 0.0: allowed is a number in \(0.0, 1.0\]"),
        ({"courant": 1.5}, r"courant = 1.5"),
        ({"kernel": "cubic"}, r"kernel = 'cubic': allowed are \['gaussian', 'quartic', 'wide_gaussian'\]"),
        ({"density": "magic"}, r"density = 'magic': allowed are"),
        ({"integrator": "euler"}, r"integrator = 'euler': allowed are"),
        ({"left_wall": "open"}, r"left_wall = 'open': allowed are \['fixed', 'moving'\]"),
        ({"spacing": "random"}, r"spacing = 'random'"),
        ({"pair_h": "max"}, r"pair_h = 'max'"),
        ({"effects": {"gravity": {}}}, r"effects key = 'gravity': allowed are"),
        ({"effects": {"artificial_viscosity": {"c": 1}}}, r"unknown parameter 'c'"),
        (
            {"effects": {"artificial_viscosity": {"a": -1.0}}},
            r"effects.artificial_viscosity.a = -1.0: allowed is a number in \[0.0, inf\)",
        ),
        ({"effects": {"wall_repulsion": {"n1": 4, "n2": 4}}}, None),
        ({"colour": "red"}, r"key 'colour'"),
    ],
)
def test_bad_configuration_names_parameter_value_and_allowed(changes, message):
    data = {"regions": REGIONS, **changes}
    with pytest.raises(ConfigError, match=message):
        config = FluidConfig.from_mapping(data)
        # cross-parameter checks happen when the effect is built
        from fluid import SPHSolver

        SPHSolver(config)


@pytest.mark.parametrize(
    "regions, message",
    [
        ([{**REGIONS[0], "rho": 0.0}, REGIONS[1]], r"GasRegion.rho = 0.0: allowed is a number > 0"),
        ([{**REGIONS[0], "p": -1.0}, REGIONS[1]], r"GasRegion.p = -1.0: allowed is a number > 0"),
        ([REGIONS[0], {**REGIONS[1], "x_start": 0.6}], r"regions\[1\].x_start = 0.6: .*no gaps"),
        ([REGIONS[0], {**REGIONS[1], "x_start": 0.4}], r"regions\[1\].x_start = 0.4: .*no overlaps"),
        ([{**REGIONS[0], "x_end": 0.0}], r"GasRegion.x_end = 0.0: allowed is a number > x_start"),
        ([], r"regions = \(\): allowed is a non-empty sequence"),
    ],
)
def test_bad_regions(regions, message):
    with pytest.raises(ConfigError, match=message):
        FluidConfig.from_mapping({"regions": regions})


def test_gas_region_and_config_are_values():
    region = GasRegion(0.0, 1.0, 1.0, 0.0, 1.0)
    with pytest.raises(AttributeError):
        region.rho = 2.0
    assert FluidConfig(regions=(region,)).x_right == 1.0
