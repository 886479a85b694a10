"""The build: valid model descriptions from the spec tables, reproducible bytes, ensure_fmu."""

from __future__ import annotations

import dataclasses
import os
import zipfile
from xml.etree import ElementTree as ET

import fmpy
import pytest
from fmpy.validation import validate_fmu

import fmus.build as build
from fmus.interface import CAPABILITY_FLAGS, FmuSpec
from fmus.model_description import check_against_spec
from fmus.model_description3 import FMI3_FLAGS
from fmus.native import SANITIZE_ENV, sanitizer
from fmus.specs import SPECS


@pytest.mark.slow
@pytest.mark.parametrize("name", build.FMU_NAMES)
def test_every_fmu_passes_fmpy_validation(built_fmus, name):
    assert validate_fmu(str(built_fmus[name])) == []


@pytest.mark.parametrize("name", build.FMU_NAMES)
def test_model_description_states_the_spec(built_fmus, name):
    spec = SPECS[name]
    md = fmpy.read_model_description(str(built_fmus[name]))
    with zipfile.ZipFile(built_fmus[name]) as archive:
        declared = ET.fromstring(archive.read("modelDescription.xml")).find("CoSimulation").attrib
    for flag in CAPABILITY_FLAGS:
        attribute = flag if spec.fmi_version == "2.0" else FMI3_FLAGS[flag]
        if attribute is not None:
            value = spec.capabilities[flag]
            assert declared[attribute] == (str(value).lower() if isinstance(value, bool) else str(value)), flag
    by_name = {v.name: v for v in md.modelVariables if v.causality != "independent"}
    assert list(by_name) == [v.name for v in spec.variables]
    for vr, var in enumerate(spec.variables):
        written = by_name[var.name]
        assert written.valueReference == vr
        assert (written.causality, written.variability) == (var.causality, var.variability)
        assert written.unit == var.unit
    outputs = [v for v in spec.variables if v.causality == "output"]
    assert [u.variable.name for u in md.outputs] == [v.name for v in outputs]
    assert all(u.dependencies == [] for u in md.outputs), "co-simulation outputs have no direct feedthrough"
    initial = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.initialUnknowns}
    assert initial == {v.name: sorted(v.initial_dependencies) for v in outputs}


def test_units_are_declared_with_si_base_units(built_fmus):
    md = fmpy.read_model_description(str(built_fmus["fsi_structure"]))
    units = {u.name: u.baseUnit for u in md.unitDefinitions}
    assert (units["N"].kg, units["N"].m, units["N"].s) == (1, 1, -2)
    assert (units["m/s2"].m, units["m/s2"].s) == (1, -2)
    assert {t.name for t in md.typeDefinitions} >= {"Force", "Length", "Velocity", "Acceleration", "Energy"}


@pytest.mark.slow
@pytest.mark.skipif(
    bool(sanitizer()),
    reason="a sanitizer build embeds the compile folder's name in its "
    "instrumentation: only the release build is reproducible",
)
def test_builds_are_byte_reproducible(built_fmus, tmp_path):
    again = build.build_all(tmp_path)
    for name, path in built_fmus.items():
        assert again[name].read_bytes() == path.read_bytes(), name


def test_python_fmus_ship_the_shim_and_pythonfmu_binary(built_fmus):
    with zipfile.ZipFile(built_fmus["fsi_structure"]) as archive:
        names = set(archive.namelist())
    assert {
        "binaries/linux64/fsi_structure.so",
        "resources/pythonfmu-export.so",
        "resources/structure_fmu.py",
        "resources/slavemodule.txt",
    } <= names
    assert not any(n.startswith("binaries/win64") for n in names)


def test_ensure_fmu_builds_once_then_reuses(tmp_path):
    first = build.ensure_fmu("c_structure", tmp_path)
    stamp = first.stat().st_mtime_ns
    os.utime(first, ns=(stamp - 10**9, stamp - 10**9))
    again = build.ensure_fmu("c_structure", tmp_path)
    assert again == first and again.stat().st_mtime_ns == stamp - 10**9, "an up-to-date FMU is not rebuilt"


def test_ensure_fmu_rebuilds_when_the_sources_change(tmp_path, monkeypatch):
    path = build.ensure_fmu("c_structure", tmp_path)
    old_guid = fmpy.read_model_description(str(path)).guid
    real_hash = build.content_hash
    monkeypatch.setattr(build, "content_hash", lambda name: real_hash(name) + "-edited")
    assert not build.is_up_to_date("c_structure", tmp_path)
    rebuilt = build.ensure_fmu("c_structure", tmp_path)
    assert fmpy.read_model_description(str(rebuilt)).guid != old_guid
    assert build.is_up_to_date("c_structure", tmp_path)


def test_ensure_fmu_replaces_a_damaged_file(tmp_path):
    (tmp_path / "c_structure.fmu").write_bytes(b"not a zip")
    path = build.ensure_fmu("c_structure", tmp_path)
    assert validate_fmu(str(path)) == []


def test_content_hash_covers_the_sources():
    labels = [label for label, _ in build._hash_inputs("fsi_structure")]
    for needed in (
        "fmus/structure_fmu.py",
        "fmus/c_shim/pythonfmu_shim.c",
        "fmus/build.py",
        "fmus/specs/structure.py",
        "fmus/specs/common.py",
        "pythonfmu.__version__",
        "fmpy/c-code/fmi2Functions.h",
        "compiler",
    ):
        assert needed in labels
    for name, layer, header in (
        ("c_structure", "fmi2.c", "fmi2Functions.h"),
        ("c_structure3", "fmi3.c", "fmi3Functions.h"),
    ):
        c_labels = [label for label, _ in build._hash_inputs(name)]
        assert {f"fmus/c_structure/{layer}", "fmus/c_structure/model.h", f"fmpy/c-code/{header}"} <= set(c_labels)
    assert len({build.content_hash(n) for n in build.FMU_NAMES}) == len(build.FMU_NAMES) == 5


def test_unknown_fmu_name_is_rejected_with_the_allowed_names(tmp_path):
    with pytest.raises(
        ValueError, match="'fsi_struct'.*fsi_structure, fsi_fluid, fsi_planar_fluid, c_structure, c_structure3"
    ):
        build.ensure_fmu("fsi_struct", tmp_path)


def test_default_build_dir_in_a_checkout_env_override_and_cache(monkeypatch, tmp_path):
    monkeypatch.delenv(build.BUILD_DIR_ENV, raising=False)
    monkeypatch.setenv(SANITIZE_ENV, "address")  # a sanitizer build goes beside the release build
    assert build.default_build_dir() == build.PACKAGE_DIR.parent / "build" / "fmus-address"
    monkeypatch.setenv(SANITIZE_ENV, "thread")
    with pytest.raises(RuntimeError, match="FSI_FMI_SANITIZE = 'thread' is not allowed: allowed values are address"):
        build.default_build_dir()
    monkeypatch.delenv(SANITIZE_ENV)
    assert build.default_build_dir() == build.PACKAGE_DIR.parent / "build" / "fmus"
    monkeypatch.setenv(build.BUILD_DIR_ENV, str(tmp_path / "mine"))
    assert build.default_build_dir() == tmp_path / "mine"
    monkeypatch.delenv(build.BUILD_DIR_ENV)
    installed = tmp_path / "site-packages" / "fmus"  # a regular install: no pyproject.toml beside it
    installed.mkdir(parents=True)
    monkeypatch.setattr(build, "PACKAGE_DIR", installed)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert build.default_build_dir() == tmp_path / "cache" / "fsi-fmi" / "fmus"


def test_check_against_spec_catches_an_adapter_that_drifted(built_fmus):
    with zipfile.ZipFile(built_fmus["fsi_structure"]) as archive:
        written = archive.read("modelDescription.xml")
    spec = SPECS["fsi_structure"]
    check_against_spec(written, spec)  # the build's own output agrees
    index = spec.value_reference("damping_work")
    variables = list(spec.variables)
    variables[index] = dataclasses.replace(variables[index], name="dissipated_energy")
    renamed = FmuSpec(spec.name, spec.description, tuple(variables), spec.capabilities)
    with pytest.raises(ValueError, match="'dissipated_energy'"):
        check_against_spec(written, renamed)
    root = ET.fromstring(written)
    root.find("ModelVariables")[0].find("Real").set("start", "5.0")
    with pytest.raises(ValueError, match="start"):
        check_against_spec(ET.tostring(root), spec)
