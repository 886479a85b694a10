"""``cosim export-ssp``: the package states the scene in SSP's terms and validates."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fmpy.ssp.ssd import read_ssd
from lxml import etree
from ssp_testing import RIGID, SEED, SEED_C, export, members

from cosim.cli import main
from cosim.errors import CosimError
from cosim.plan import build_plan
from cosim.ssp.schemas import NSMAP

FSI = {"fsi": "urn:fsi-fmi:ssp:scene:1", "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}


def ssd(package):
    return etree.fromstring(members(package)["SystemStructure.ssd"])


def parameters(package, component):
    root = etree.fromstring(members(package)[f"resources/{component}.ssv"])
    return {p.get("name"): p[0].get("value") for p in root.iterfind("ssv:Parameters/ssv:Parameter", NSMAP)}


def test_fmpy_reads_and_validates_the_package(seed_package):
    _, package = seed_package
    description = read_ssd(str(package), validate=True)  # fmpy's own reader and schemas, the .ssv files too
    components = {c.name: c for c in description.system.elements}
    assert {name: c.source for name, c in components.items()} == {
        "fluid": "resources/fsi_fluid.fmu",
        "structure": "resources/fsi_structure.fmu",
    }
    [fluid_set] = components["fluid"].parameterBindings[0].parameterValues
    assert {p.name for p in fluid_set.parameters} == {"config", "wall_motion"}


def test_components_carry_the_fmus_and_every_parameter_the_plan_sets(seed_package):
    scenario, package = seed_package
    plan = build_plan(scenario)
    try:
        files = members(package)
        assert files["resources/fsi_fluid.fmu"] == Path(plan.fluid.fmu.path).read_bytes()
        assert files["resources/fsi_structure.fmu"] == Path(plan.structure.fmu.path).read_bytes()
        fluid = parameters(package, "fluid")
        assert json.loads(fluid.pop("config")) == json.loads(scenario.fluid.config_json)
        assert fluid == {"wall_motion": scenario.coupling.wall_motion}
        assert set(plan.fluid.parameters) - {"config", "wall_motion"} == {"snapshot_times", "snapshot_file"}
        structure = parameters(package, "structure")
        assert structure == {
            name: str(value) if isinstance(value, str) else repr(float(value))
            for name, value in plan.structure.parameters.items()
        }
        assert {"stiffness": "100000.0", "damping": "0.01", "stiffness_cubic": "0.0"}.items() <= structure.items()
    finally:
        plan.close()


def test_connectors_have_the_fmus_units(seed_package):
    _, package = seed_package
    root = ssd(package)
    units = {
        (c.getparent().getparent().get("name"), c.get("name")): (c.get("kind"), c[0].get("unit"))
        for c in root.iterfind(".//ssd:Connector", NSMAP)
    }
    assert units[("fluid", "wall_pressure")] == ("output", "Pa")
    assert units[("fluid", "wall_displacement")] == ("input", "m")
    assert units[("structure", "force")] == ("input", "N")
    assert units[("structure", "velocity")] == ("output", "m/s")
    defined = {u.get("name"): dict(u[0].attrib) for u in root.iterfind("ssd:Units/ssc:Unit", NSMAP)}
    assert defined["N"] == {"kg": "1", "m": "1", "s": "-2"} and defined["Pa"] == {"kg": "1", "m": "-1", "s": "-2"}


def test_connections_are_the_pistons_linear_transformations(seed_package):
    scenario, package = seed_package
    area, ambient = scenario.interface.area, scenario.interface.ambient_pressure
    rows = {}
    for c in ssd(package).iterfind(".//ssd:Connection", NSMAP):
        t = c.find("ssc:LinearTransformation", NSMAP)
        factor, offset = (float(t.get("factor")), float(t.get("offset"))) if t is not None else (1.0, 0.0)
        rows[(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))] = (
            factor,
            offset,
            c.get("suppressUnitConversion"),
        )
    assert rows == {
        ("fluid", "wall_pressure", "structure", "force"): (-area, area * ambient, "true"),
        ("structure", "displacement", "fluid", "wall_displacement"): (1.0, 0.0, None),
        ("structure", "velocity", "fluid", "wall_velocity"): (1.0, 0.0, None),
    }


def test_against_x_flips_the_transformations(tmp_path):
    _, package = export(SEED, tmp_path / "flipped.ssp", "structure.orientation=against_x")
    factors = {
        c.get("endConnector"): float(c.find("ssc:LinearTransformation", NSMAP).get("factor"))
        for c in ssd(package).iterfind(".//ssd:Connection", NSMAP)
    }
    assert factors == {"force": 0.01, "wall_displacement": -1.0, "wall_velocity": -1.0}


def test_default_experiment_and_the_coupling_step(seed_package):
    scenario, package = seed_package
    experiment = ssd(package).find("ssd:DefaultExperiment", NSMAP)
    assert (float(experiment.get("startTime")), float(experiment.get("stopTime"))) == (
        scenario.timing.t0,
        scenario.timing.t1,
    )
    [step] = experiment.iterfind(".//fsi:CouplingStep", FSI)
    [osp] = experiment.iterfind(".//osp:FixedStepAlgorithm", FSI)
    assert float(step.get("value")) == float(osp.get("baseStepSize")) == scenario.timing.H


def test_a_foreign_structure_keeps_its_names_and_roles(tmp_path):
    scenario, package = export(SEED_C, tmp_path / "c.ssp")
    root = ssd(package)
    [scene] = root.iterfind(".//fsi:Scene", FSI)
    assert {r.get("name"): r.get("connector") for r in scene.iterfind("fsi:Role", FSI)} == dict(
        scenario.structure.variables
    )
    assert parameters(package, "structure") == {"m": "0.5", "h_max": "1e-06", "k": "100000.0", "k3": "0.0", "d": "0.01"}
    force = next(c for c in root.iterfind(".//ssd:Connection", NSMAP) if c.get("endConnector") == "F")
    assert force.get("suppressUnitConversion") is None  # the FMU's F declares no unit: nothing to convert


def test_a_rigid_tube_is_the_fluid_alone(tmp_path):
    _, package = export(RIGID, tmp_path / "rigid.ssp")
    root = ssd(package)
    assert [c.get("name") for c in root.iterfind(".//ssd:Component", NSMAP)] == ["fluid"]
    assert root.find(".//ssd:Connections", NSMAP) is None


def test_one_way_is_refused_naming_the_mode(tmp_path):
    with pytest.raises(CosimError, match="coupling.mode 'one_way'.*allowed: two_way"):
        export(SEED, tmp_path / "one_way.ssp", "coupling.mode=one_way")
    assert not (tmp_path / "one_way.ssp").exists()


def test_cli_refuses_to_overwrite_unless_told(tmp_path, capsys):
    out = tmp_path / "seed.ssp"
    out.write_text("user data")
    assert main(["export-ssp", str(SEED), "-o", str(out)]) == 1
    assert "exists; refusing to overwrite it" in capsys.readouterr().err
    assert out.read_text() == "user data"
    assert main(["export-ssp", str(SEED), "-o", str(out), "--overwrite", "-q"]) == 0
    assert out.read_bytes()[:2] == b"PK" and capsys.readouterr().out.strip() == str(out)
    assert [p.name for p in tmp_path.iterdir()] == ["seed.ssp"]  # no temporary file left behind


def test_a_connector_without_a_type_is_written_as_ssp_allows_it(tmp_path):
    """SSP 1.0 makes a connector's type optional; one read without a type writes back without it."""
    from cosim.ssp import Component, Connector, SystemStructure
    from cosim.ssp.schemas import schema_problems
    from cosim.ssp.write import _ssd

    untyped = Connector("u", "input", None, None)
    typed = Connector("y", "output", "Real", "m")
    system = SystemStructure("s", (Component("c", "resources/c.fmu", (untyped, typed)),))
    root = _ssd(system)
    assert schema_problems(root, "ssd", "SystemStructure.ssd") == []
    connectors = {c.get("name"): c for c in root.iterfind(".//ssd:Connector", NSMAP)}
    assert len(connectors["u"]) == 0
    assert [etree.QName(child).localname for child in connectors["y"]] == ["Real"]
