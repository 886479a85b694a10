"""Bad packages are refused before the run, naming the file, the element and what is allowed."""

from __future__ import annotations

import pytest
from ssp_testing import rewritten

from cosim.cli import main
from cosim.errors import ScenarioError
from cosim.scenario import load_scenario

SSD, STRUCTURE_SSV, FLUID_SSV = "SystemStructure.ssd", "resources/structure.ssv", "resources/fluid.ssv"


def _edit(member, old, new):
    def edit(name, text):
        if name != member:
            return text
        assert old in text, (old, name)
        return text.replace(old, new, 1)

    return edit


#: name -> (how the seed package is spoiled: rewritten()'s keywords, what the message must say)
CASES = {
    "no_ssd": (
        {"drop": (SSD,)},
        [f"{SSD}: not found in the package (it holds: resources/", "allowed: an SSP package with"],
    ),
    "schema_violation": (
        {"edit": _edit(SSD, 'name="force" kind="input"', 'name="force" kind="sideways"')},
        [f"{SSD} line", "'sideways'", "schema SystemStructureDescription.xsd"],
    ),
    "unknown_end_connector": (
        {
            "edit": _edit(
                SSD, 'endElement="structure" endConnector="force"', 'endElement="structure" endConnector="forse"'
            )
        },
        [
            SSD,
            "<Connection fluid.wall_pressure -> structure.forse>",
            "endConnector = 'forse': component 'structure' has no such connector; allowed: force, ",
        ],
    ),
    "unknown_component": (
        {"edit": _edit(SSD, 'endElement="structure" endConnector="force"', 'endElement="piston" endConnector="force"')},
        ["endElement = 'piston': no such component; allowed: fluid, structure"],
    ),
    "reversed_connection": (
        {
            "edit": _edit(
                SSD,
                'startElement="structure" startConnector="displacement" '
                'endElement="fluid" endConnector="wall_displacement"',
                'startElement="fluid" startConnector="wall_displacement" '
                'endElement="structure" endConnector="displacement"',
            )
        },
        ["the start connector fluid.wall_displacement has kind 'input'; allowed: the start an output"],
    ),
    "connector_unit": (
        {
            "edit": _edit(
                SSD,
                '<ssd:Connector name="force" kind="input">\n            <ssc:Real unit="N"',
                '<ssd:Connector name="force" kind="input">\n            <ssc:Real unit="kN"',
            )
        },
        [
            SSD,
            "<Connector name='force'> of component 'structure'",
            "unit = 'kN' but fsi_structure.force is in 'N'; allowed: unit 'N'",
        ],
    ),
    "connection_units": (
        {"edit": _edit(SSD, ' suppressUnitConversion="true"', "")},
        [
            SSD,
            "<Connection fluid.wall_pressure -> structure.force>",
            "connects 'Pa' to 'N'",
            "allowed: the same unit at both ends, or suppressUnitConversion",
        ],
    ),
    "fmu_missing": (
        {"drop": ("resources/fsi_structure.fmu",)},
        [
            SSD,
            "<Component name='structure'>",
            "source = 'resources/fsi_structure.fmu' is not in the package; its FMUs: resources/fsi_fluid.fmu",
        ],
    ),
    "parameter_file_missing": ({"drop": (STRUCTURE_SSV,)}, [f"{STRUCTURE_SSV}: not found in the package"]),
    "unknown_parameter": (
        {"edit": _edit(STRUCTURE_SSV, 'name="mass"', 'name="mas"')},
        [
            STRUCTURE_SSV,
            "<Parameter name='mas'> of component 'structure'",
            "has no variable 'mas' (did you mean 'mass'?); allowed: its parameters and inputs",
        ],
    ),
    "parameter_type": (
        {"edit": _edit(STRUCTURE_SSV, '<ssv:Real value="0.5" unit="kg"/>', '<ssv:String value="0.5"/>')},
        [STRUCTURE_SSV, "a value of type String but fsi_structure.mass is Real; allowed: Real"],
    ),
    "parameter_unit": (
        {"edit": _edit(STRUCTURE_SSV, 'unit="kg"', 'unit="g"')},
        [STRUCTURE_SSV, "unit = 'g' but fsi_structure.mass is in 'kg'"],
    ),
    "master_parameter": (
        {
            "edit": _edit(
                FLUID_SSV,
                "</ssv:Parameters>",
                '<ssv:Parameter name="snapshot_file"><ssv:String value="out.h5"/></ssv:Parameter></ssv:Parameters>',
            )
        },
        [
            FLUID_SSV,
            "<Parameter name='snapshot_file'>",
            "set by the master running the package",
            "allowed: config, wall_motion",
        ],
    ),
    "not_a_piston_connection": (
        {"edit": _edit(SSD, 'startConnector="wall_pressure"', 'startConnector="min_pressure"')},
        [
            SSD,
            "<Connection fluid.min_pressure -> structure.force>: is not one of the piston's connections",
            "allowed: fluid.wall_pressure -> structure.force",
        ],
    ),
    "unit_along_a_connection": (
        {
            "edit": _edit(
                SSD, 'startConnector="velocity" endElement="fluid"', 'startConnector="acceleration" endElement="fluid"'
            )
        },
        ["<Connection structure.acceleration -> fluid.wall_velocity>: connects 'm/s2' to 'm/s'"],
    ),
    "bad_fluid_config": (
        {"edit": _edit(FLUID_SSV, "&quot;gamma&quot;", "&quot;gama&quot;")},
        [
            FLUID_SSV,
            "<Parameter name='config'>",
            "key 'gama': a scenario's fluid section cannot state it; allowed keys: regions",
        ],
    ),
    "bad_annotation": (
        {"edit": _edit(SSD, "<fsi:Settings>{", "<fsi:Settings>{{")},
        [
            SSD,
            "<Annotation type='fsi-fmi.scene'>",
            "<Settings>",
            "is not JSON",
            "allowed: a JSON object of scenario keys",
        ],
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_bad_package_is_refused_naming_file_element_and_what_is_allowed(seed_package, tmp_path, name):
    _, package = seed_package
    spoil, expected = CASES[name]
    bad = rewritten(package, tmp_path / f"{name}.ssp", **spoil)
    with pytest.raises(ScenarioError) as raised:
        load_scenario(bad)
    text = str(raised.value)
    assert text.startswith(str(bad)), text
    for part in expected:
        assert part in text, (part, text)


def test_not_a_zip_archive(tmp_path):
    bad = tmp_path / "text.ssp"
    bad.write_text("not a zip")
    with pytest.raises(ScenarioError, match="not an SSP package .*allowed: a zip archive with SystemStructure.ssd"):
        load_scenario(bad)


def test_cosim_run_refuses_before_anything_runs(seed_package, tmp_path, capsys):
    _, package = seed_package
    bad = rewritten(package, tmp_path / "bad.ssp", drop=("resources/fsi_structure.fmu",))
    out = tmp_path / "results.h5"
    assert main(["run", str(bad), "-o", str(out), "-q"]) == 1
    assert "is not in the package" in capsys.readouterr().err
    assert not out.exists()
