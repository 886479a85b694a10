"""Write ``modelDescription.xml`` (FMI 2.0 co-simulation) from an :class:`~fmus.interface.FmuSpec`.

pythonfmu 0.7 writes no units, no declared types, no ``InitialUnknowns``, no output
``dependencies``, a random GUID and the build time.  Rather than patching its XML piece by piece,
the build checks that pythonfmu registered exactly the variables of the spec (same names, value
references, causalities, variabilities and start values: :func:`check_against_spec`) and then
replaces the file by :func:`render`, which is deterministic: the GUID is derived from the sources'
content hash and no date is written, so the same sources give the same bytes.
"""

from __future__ import annotations

import math
import uuid
from typing import Any
from xml.etree import ElementTree as ET

from .interface import QUANTITIES, UNITS, FmuSpec, Variable

#: pythonfmu's log categories; the C structure FMU uses the same names.
LOG_CATEGORIES = {
    "logStatusWarning": "Log messages with fmi2Warning status.",
    "logStatusDiscard": "Log messages with fmi2Discard status.",
    "logStatusError": "Log messages with fmi2Error status.",
    "logStatusFatal": "Log messages with fmi2Fatal status.",
    "logAll": "Log all messages.",
}

_GUID_NAMESPACE = uuid.UUID("6f0e3c1e-8f0b-4f57-9a43-4c2b8d1e2a10")


def guid_for(content_hash: str) -> str:
    """A GUID that changes exactly when the FMU's sources change."""
    return "{" + str(uuid.uuid5(_GUID_NAMESPACE, content_hash)) + "}"


def _format_value(var: Variable, value: Any) -> str:
    if var.type == "Real":
        return repr(float(value))
    if var.type == "Integer":
        return str(int(value))
    if var.type == "Boolean":
        return "true" if value else "false"
    return str(value)


def render(spec: FmuSpec, guid: str, generation_tool: str) -> bytes:
    """The complete model description of ``spec`` as UTF-8 bytes."""
    root = ET.Element(
        "fmiModelDescription",
        {
            "fmiVersion": "2.0",
            "modelName": spec.name,
            "guid": guid,
            "description": spec.description,
            "generationTool": generation_tool,
            "variableNamingConvention": "structured",
            "numberOfEventIndicators": "0",
        },
    )
    flags = {"modelIdentifier": spec.name}
    for flag, value in spec.capabilities.items():
        flags[flag] = str(value).lower() if isinstance(value, bool) else str(value)
    ET.SubElement(root, "CoSimulation", flags)

    units = sorted({v.unit for v in spec.variables if v.unit is not None})
    if units:
        unit_defs = ET.SubElement(root, "UnitDefinitions")
        for unit in units:
            unit_el = ET.SubElement(unit_defs, "Unit", {"name": unit})
            ET.SubElement(unit_el, "BaseUnit", {k: str(e) for k, e in UNITS[unit].items()})
        type_defs = ET.SubElement(root, "TypeDefinitions")
        for unit in units:
            simple = ET.SubElement(type_defs, "SimpleType", {"name": QUANTITIES[unit]})
            ET.SubElement(simple, "Real", {"quantity": QUANTITIES[unit], "unit": unit})

    categories = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES.items():
        ET.SubElement(categories, "Category", {"name": name, "description": text})

    variables = ET.SubElement(root, "ModelVariables")
    for vr, var in enumerate(spec.variables):
        attrs = {"name": var.name, "valueReference": str(vr)}
        if var.description:
            attrs["description"] = var.description
        attrs["causality"] = var.causality
        attrs["variability"] = var.variability
        if var.initial is not None:
            attrs["initial"] = var.initial
        sv = ET.SubElement(variables, "ScalarVariable", attrs)
        type_attrs = {}
        if var.unit is not None:
            type_attrs["declaredType"] = QUANTITIES[var.unit]
            type_attrs["unit"] = var.unit
        if var.type in ("Real", "Integer") and var.choices is None:
            if var.minimum is not None:
                type_attrs["min"] = _format_value(var, var.minimum)
            if var.maximum is not None:
                type_attrs["max"] = _format_value(var, var.maximum)
        if var.start is not None:
            type_attrs["start"] = _format_value(var, var.start)
        ET.SubElement(sv, var.type, type_attrs)

    structure = ET.SubElement(root, "ModelStructure")
    index = {v.name: i + 1 for i, v in enumerate(spec.variables)}
    outputs = spec.of_causality("output")
    if outputs:
        outputs_el = ET.SubElement(structure, "Outputs")
        for var in outputs:
            # co-simulation outputs are computed by doStep: no direct feedthrough from any input
            ET.SubElement(outputs_el, "Unknown", {"index": str(index[var.name]), "dependencies": ""})
        initial_el = ET.SubElement(structure, "InitialUnknowns")
        for var in outputs:
            deps = " ".join(str(i) for i in sorted(index[d] for d in var.initial_dependencies))
            ET.SubElement(initial_el, "Unknown", {"index": str(index[var.name]), "dependencies": deps})

    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def check_against_spec(xml_bytes: bytes, spec: FmuSpec) -> None:
    """Raise ``ValueError`` unless the variables in ``xml_bytes`` (as pythonfmu wrote them from the
    registered variables) are exactly those of ``spec``, in value-reference order."""
    root = ET.fromstring(xml_bytes)
    found = root.find("ModelVariables")
    written = [] if found is None else list(found)
    problems = []
    if len(written) != len(spec.variables):
        problems.append(f"{len(written)} variables registered, spec has {len(spec.variables)}")
    for sv, var in zip(written, spec.variables):
        where = f"variable {var.name!r}"
        if sv.get("name") != var.name:
            problems.append(f"{where}: registered as {sv.get('name')!r}")
            continue
        written_vr = sv.get("valueReference")
        if written_vr is None or int(written_vr) != spec.value_reference(var.name):
            problems.append(f"{where}: valueReference {sv.get('valueReference')}")
        for attr in ("causality", "variability"):
            if sv.get(attr) != getattr(var, attr):
                problems.append(f"{where}: {attr}={sv.get(attr)!r}, spec {getattr(var, attr)!r}")
        type_el = sv[0] if len(sv) else None
        if type_el is None or type_el.tag != var.type:
            problems.append(f"{where}: type {None if type_el is None else type_el.tag}, spec {var.type}")
            continue
        start = type_el.get("start")
        if var.start is not None and not _same_start(var, start):
            problems.append(f"{where}: start {start!r} in the adapter, spec {var.start!r}")
    if problems:
        raise ValueError(f"FMU {spec.name!r}: adapter and spec disagree: " + "; ".join(problems))


def _same_start(var: Variable, start: str | None) -> bool:
    if start is None:
        return False
    if var.type == "Real":
        return math.isclose(float(start), float(var.start), rel_tol=1e-15, abs_tol=0.0)
    if var.type == "Integer":
        return int(start) == int(var.start)
    if var.type == "Boolean":
        return start.lower() in ("true", "1") if var.start else start.lower() in ("false", "0")
    return start == str(var.start)
