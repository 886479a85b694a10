"""``cosim run system.ssp``: a package reads back as a scene; a scenario may name one."""

from __future__ import annotations

import logging
import re
import zipfile

import pytest
from ssp_testing import RIGID, SEED, SEED_C, export, members, rewritten

from cosim.errors import ScenarioError
from cosim.scenario import load_scenario, resolve_data

ROUND_TRIPS = {
    "seed": (SEED, ()),
    "seed_parallel": (SEED, ("coupling.strategy=parallel", "coupling.predictor=none")),
    "c_structure": (SEED_C, ()),
    "rigid": (RIGID, ()),
    "against_x_at_rest_elsewhere": (
        SEED_C,
        ("structure.orientation=against_x", "structure.rest_position=0.25", "structure.parameters.s0=0.25"),
    ),
    "no_damper_cubic_spring": (
        SEED,
        ("structure.effects.damping=null", "structure.effects.spring.stiffness_cubic=1e9"),
    ),
    "implicit_and_other_gas": (
        SEED,
        (
            "coupling.strategy=implicit",
            "fluid.n_particles=300",
            "fluid.kernel=quartic",
            "piston.ambient_pressure=101325",
            "piston.area=0.0123",
            "fluid.effects.heat_conduction={}",
            "coupling.wall_motion=linear",
        ),
    ),
}


@pytest.mark.parametrize("name", sorted(ROUND_TRIPS))
def test_an_exported_package_reads_back_as_the_same_scene(tmp_path, name):
    scenario_file, overrides = ROUND_TRIPS[name]
    original, package = export(scenario_file, tmp_path / f"{name}.ssp", *overrides)
    imported = load_scenario(package)
    assert imported.mapping() == original.mapping()
    assert imported.digest == original.digest


def test_a_folder_and_an_ssd_file_read_as_the_archive(seed_package, tmp_path):
    original, package = seed_package
    with zipfile.ZipFile(package) as archive:
        archive.extractall(tmp_path / "unzipped")
    assert load_scenario(tmp_path / "unzipped").digest == original.digest
    assert load_scenario(tmp_path / "unzipped" / "SystemStructure.ssd").digest == original.digest


def test_overrides_apply_to_the_packages_scene(seed_package):
    _, package = seed_package
    scenario = load_scenario(package, ["end_time=1e-4", "coupling.strategy=parallel", "output.snapshot_times=[]"])
    assert (scenario.timing.t1, scenario.timing.n_steps, scenario.coupling.strategy) == (1e-4, 10, "parallel")


def test_a_scenario_names_a_package_and_adds_what_it_does_not_say(seed_package, tmp_path):
    original, package = seed_package
    (tmp_path / "run.yaml").write_text(
        f"system: {package}\ncoupling: {{strategy: implicit}}\noutput: {{snapshot_times: [], record_every: 2}}\n"
    )
    scenario = load_scenario(tmp_path / "run.yaml")
    assert scenario.coupling.strategy == "implicit" and scenario.output.record_every == 2
    assert scenario.fluid == original.fluid and scenario.interface == original.interface
    assert scenario.structure == original.structure and scenario.timing == original.timing


def test_a_mapping_names_a_package_relative_to_its_folder(seed_package):
    original, package = seed_package
    scenario = resolve_data(
        {"system": {"package": package.name, "fluid": "fluid", "structure": "structure"}}, base_dir=package.parent
    )
    assert scenario.digest == original.digest


def test_a_scenario_contradicting_its_package_is_refused_naming_both(seed_package, tmp_path):
    _, package = seed_package
    (tmp_path / "bad.yaml").write_text(
        f"system: {package}\nend_time: 0.01\nstructure: {{effects: {{spring: {{stiffness: 2.0e5}}}}}}\n"
    )
    with pytest.raises(ScenarioError) as raised:
        load_scenario(tmp_path / "bad.yaml")
    text = str(raised.value)
    assert "end_time: the scenario gives 0.01, the package states 0.03" in text and "<DefaultExperiment>" in text
    assert (
        "structure.effects.spring.stiffness: the scenario gives 200000.0, the package states 100000.0" in text
        and "resources/structure.ssv" in text
        and "<Parameter name='stiffness'>" in text
    )


def _foreign(text):
    """The package as another tool might write it: no annotations of ours, its own component names."""
    text = re.sub(r"\s*<ssd:Annotations>.*?</ssd:Annotations>", "", text, flags=re.S)
    for old, new in (("fluid", "gas"), ("structure", "piston")):
        text = text.replace(f'name="{old}"', f'name="{new}"').replace(f'Element="{old}"', f'Element="{new}"')
    return text


def test_roles_and_settings_from_the_scenario_for_a_package_without_our_annotation(tmp_path):
    original, package = export(SEED_C, tmp_path / "c.ssp")
    foreign = rewritten(package, tmp_path / "foreign.ssp", edit=lambda name, text: _foreign(text))
    assert b"fsi-fmi.scene" not in members(foreign)["SystemStructure.ssd"]
    (tmp_path / "run.yaml").write_text(
        f"system: {{package: {foreign.name}, fluid: gas, structure: piston}}\n"
        "structure:\n"
        "  variables: {force: F, displacement: s, velocity: v, acceleration: a}\n"
        "  parameter_names: {stiffness: k, stiffness_cubic: k3, damping: d, mass: m}\n"
        "  input_hold: constant\n"
        "  effects: {spring: {}}\n"  # damping: named by its non-zero value in the parameter set
        "coupling: {step: 1.0e-5, predictor: second_order}\n"
    )
    scenario = load_scenario(tmp_path / "run.yaml")
    assert scenario.fluid == original.fluid and scenario.timing == original.timing
    assert scenario.interface == original.interface  # the piston's area and ambient pressure from the connections
    assert scenario.structure == original.structure


def test_a_project_fmu_built_from_other_sources_runs_as_the_current_build_with_a_warning(
    seed_package, monkeypatch, caplog
):
    import cosim.scenario.package as package_module

    original, package = seed_package
    monkeypatch.setattr(package_module, "content_hash", lambda name: "other sources")
    with caplog.at_level(logging.WARNING, logger="cosim.scenario.package"):
        scenario = load_scenario(package)
    assert scenario.digest == original.digest
    warned = [r.getMessage() for r in caplog.records]
    assert len(warned) == 2 and all("was built from other sources than this checkout's" in w for w in warned)
