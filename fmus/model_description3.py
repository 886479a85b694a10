"""Write an FMI 3.0 co-simulation ``modelDescription.xml`` from an :class:`~fmus.interface.FmuSpec`.

The same table as the FMI 2.0 description (:mod:`fmus.model_description`), in FMI 3.0's terms:
``Float64`` variables, the mandatory independent variable ``time`` (value reference
``len(spec.variables)``), capability flags under FMI 3.0's spellings, ``ModelStructure`` by
value reference. FMI 3.0 has no ``canInterpolateInputs``: a spec that declares it gets
``providesIntermediateUpdate="true"`` and ``intermediateUpdate="true"`` on its Real inputs (the
importer sets them inside ``doStep``); FMI 2.0-only flags are left out.
"""

from __future__ import annotations

from xml.etree import ElementTree as ET

from .interface import QUANTITIES, UNITS, FmuSpec
from .model_description import LOG_CATEGORIES, _format_value

#: FMI 2.0 capability flag -> its FMI 3.0 attribute (None: no FMI 3.0 counterpart)
FMI3_FLAGS = {
    "needsExecutionTool": "needsExecutionTool",
    "canHandleVariableCommunicationStepSize": "canHandleVariableCommunicationStepSize",
    "canInterpolateInputs": "providesIntermediateUpdate",
    "maxOutputDerivativeOrder": "maxOutputDerivativeOrder",
    "canRunAsynchronuously": None,
    "canBeInstantiatedOnlyOncePerProcess": "canBeInstantiatedOnlyOncePerProcess",
    "canNotUseMemoryManagementFunctions": None,
    "canGetAndSetFMUstate": "canGetAndSetFMUState",
    "canSerializeFMUstate": "canSerializeFMUState",
    "providesDirectionalDerivative": "providesDirectionalDerivatives",
}
_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


def render3(spec: FmuSpec, token: str, generation_tool: str) -> bytes:
    """The complete FMI 3.0 model description of ``spec`` as UTF-8 bytes."""
    root = ET.Element(
        "fmiModelDescription",
        {
            "fmiVersion": "3.0",
            "modelName": spec.name,
            "instantiationToken": token,
            "description": spec.description,
            "generationTool": generation_tool,
            "variableNamingConvention": "structured",
        },
    )
    flags = {"modelIdentifier": spec.name}
    for flag, value in spec.capabilities.items():
        attribute = FMI3_FLAGS[flag]
        if attribute is not None:
            flags[attribute] = str(value).lower() if isinstance(value, bool) else str(value)
    ET.SubElement(root, "CoSimulation", flags)

    units = sorted({v.unit for v in spec.variables if v.unit is not None})
    if units:
        unit_defs = ET.SubElement(root, "UnitDefinitions")
        for unit in units:
            ET.SubElement(
                ET.SubElement(unit_defs, "Unit", {"name": unit}),
                "BaseUnit",
                {k: str(e) for k, e in UNITS[unit].items()},
            )
        type_defs = ET.SubElement(root, "TypeDefinitions")
        for unit in units:
            ET.SubElement(
                type_defs, "Float64Type", {"name": QUANTITIES[unit], "quantity": QUANTITIES[unit], "unit": unit}
            )
    categories = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES.items():
        ET.SubElement(categories, "Category", {"name": name, "description": text.replace("fmi2", "fmi3")})

    interpolates = bool(spec.capabilities.get("canInterpolateInputs"))
    variables = ET.SubElement(root, "ModelVariables")
    ET.SubElement(
        variables,
        "Float64",
        {
            "name": "time",
            "valueReference": str(len(spec.variables)),
            "causality": "independent",
            "variability": "continuous",
            "description": "Simulation time",
        },
    )
    for vr, var in enumerate(spec.variables):
        attrs = {"name": var.name, "valueReference": str(vr)}
        if var.description:
            attrs["description"] = var.description
        attrs["causality"] = var.causality
        attrs["variability"] = var.variability
        if var.initial is not None:
            attrs["initial"] = var.initial
        if var.unit is not None:
            attrs["declaredType"] = QUANTITIES[var.unit]
            attrs["unit"] = var.unit
        if var.type in ("Real", "Integer") and var.choices is None:
            if var.minimum is not None:
                attrs["min"] = _format_value(var, var.minimum)
            if var.maximum is not None:
                attrs["max"] = _format_value(var, var.maximum)
        if var.start is not None:
            attrs["start"] = _format_value(var, var.start)
        if interpolates and var.causality == "input" and var.type == "Real":
            attrs["intermediateUpdate"] = "true"
        ET.SubElement(variables, _TYPES[var.type], attrs)

    structure = ET.SubElement(root, "ModelStructure")
    vrs = {v.name: i for i, v in enumerate(spec.variables)}
    outputs = spec.of_causality("output")
    for var in outputs:
        # co-simulation outputs are computed by doStep: no direct feedthrough from any input
        ET.SubElement(structure, "Output", {"valueReference": str(vrs[var.name]), "dependencies": ""})
    for var in outputs:
        deps = " ".join(str(vrs[d]) for d in sorted(var.initial_dependencies, key=vrs.__getitem__))
        ET.SubElement(structure, "InitialUnknown", {"valueReference": str(vrs[var.name]), "dependencies": deps})

    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
