"""Writing a :class:`~.model.SystemStructure` as an SSP 1.0 package (``.ssp``: a zip archive).

The archive holds ``SystemStructure.ssd`` at its root and, under ``resources/``, every
component's FMU and one parameter set per component that has parameters (``<component>.ssv``,
bound to it by ``ssd:ParameterBinding``). Each document is validated against the SSP schemas
before anything is written; the archive is written next to its destination and renamed into place,
and an existing file is replaced only when asked.
"""

from __future__ import annotations

import os
import tempfile
import zipfile
from pathlib import Path
from typing import Mapping

from lxml import etree
from lxml.builder import ElementMaker

from ..errors import CosimError
from .annotation import NAMESPACE, OSP_NAMESPACE, OSP_TYPE, SCENE_TYPE, STEP_TYPE
from .model import Component, Connection, Connector, Experiment, Parameter, SystemStructure
from .schemas import NSMAP, RESOURCES, SSC, SSD, SSD_FILE, SSV, VERSION, schema_problems

_SSD = ElementMaker(namespace=SSD, nsmap=NSMAP)
_SSC = ElementMaker(namespace=SSC, nsmap=NSMAP)
_SSV = ElementMaker(namespace=SSV, nsmap={"ssv": SSV})
_FSI = ElementMaker(namespace=NAMESPACE, nsmap={"fsi": NAMESPACE})
_OSP = ElementMaker(namespace=OSP_NAMESPACE, nsmap={"osp": OSP_NAMESPACE})
GENERATION_TOOL = "fsi-fmi (cosim export-ssp)"


def parameter_file(component: Component) -> str:
    """Where a component's parameter set goes in the package."""
    return f"{RESOURCES}/{component.name}.ssv"


def write_package(system: SystemStructure, out: str | os.PathLike[str], overwrite: bool = False) -> Path:
    """Write ``system`` as the SSP package ``out``; every component's ``path`` is its FMU file."""
    out = Path(out)
    if out.exists() and not overwrite:
        raise CosimError(f"{out} exists; refusing to overwrite it (give --overwrite to replace it, or another -o)")
    documents = {SSD_FILE: _ssd(system)}
    for component in system.components:
        if component.parameters:
            documents[parameter_file(component)] = _ssv(component)
    problems = [
        p for name, root in documents.items() for p in schema_problems(root, "ssd" if name == SSD_FILE else "ssv", name)
    ]
    if problems:  # a bug of the writer, never the user's: say so with what the schema says
        raise CosimError(
            "the SSP documents written do not validate against the SSP 1.0 schemas:\n  - " + "\n  - ".join(problems)
        )
    missing = [f"{c.name}: {c.path}" for c in system.components if c.path is None or not Path(c.path).is_file()]
    if missing:
        raise CosimError(f"cannot write {out}: FMU file(s) not found: {', '.join(missing)}")
    out.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{out.name}.", dir=out.parent)
    os.close(handle)
    try:
        with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as archive:
            for name, root in documents.items():
                archive.writestr(name, etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))
            for component in system.components:
                assert component.path is not None  # refused above when missing
                archive.write(component.path, component.source, compress_type=zipfile.ZIP_STORED)
        os.replace(temporary, out)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return out


def _ssd(system: SystemStructure) -> etree._Element:
    elements = _SSD.Elements(*(_component(c) for c in system.components))
    parts = [elements]
    if system.connections:
        parts.append(_SSD.Connections(*(_connection(c) for c in system.connections)))
    attrs = {"name": system.name}
    if system.description:
        attrs["description"] = system.description
    root = [_SSD.System(*parts, **attrs)]
    if system.units:
        root.append(_SSD.Units(*(_unit(name, base) for name, base in sorted(system.units.items()))))
    root.append(_experiment(system.experiment))
    if system.scene is not None:
        root.append(_SSD.Annotations(_SSC.Annotation(system.scene.write(_FSI), type=SCENE_TYPE)))
    document = _SSD.SystemStructureDescription(*root, version=VERSION, name=system.name, generationTool=GENERATION_TOOL)
    # every prefix declared once, on the root: libcosim reads the annotations' elements by their literal
    # prefixed names and takes a namespace declaration on its osp:Algorithm for an algorithm it does not know
    etree.cleanup_namespaces(document, top_nsmap={**NSMAP, "fsi": NAMESPACE, "osp": OSP_NAMESPACE})
    return document


def _component(component: Component) -> etree._Element:
    parts = [_SSD.Connectors(*(_connector(c) for c in component.connectors))]
    if component.parameters:
        parts.append(_SSD.ParameterBindings(_SSD.ParameterBinding(source=parameter_file(component))))
    return _SSD.Component(*parts, name=component.name, source=component.source)


def _connector(connector: Connector) -> etree._Element:
    attrs = {"unit": connector.unit} if connector.unit and connector.type == "Real" else {}
    typed = [getattr(_SSC, connector.type)(**attrs)] if connector.type is not None else []  # SSP: the type is optional
    return _SSD.Connector(*typed, name=connector.name, kind=connector.kind)


def _connection(connection: Connection) -> etree._Element:
    attrs = {
        "startElement": connection.start_element,
        "startConnector": connection.start_connector,
        "endElement": connection.end_element,
        "endConnector": connection.end_connector,
    }
    if connection.suppress_unit_conversion:
        attrs["suppressUnitConversion"] = "true"
    children = []
    if (connection.factor, connection.offset) != (1.0, 0.0):
        children.append(
            _SSC.LinearTransformation(factor=repr(float(connection.factor)), offset=repr(float(connection.offset)))
        )
    return _SSD.Connection(*children, **attrs)


def _unit(name: str, base: Mapping[str, float]) -> etree._Element:
    attrs = {key: str(int(value)) for key, value in base.items() if key not in ("factor", "offset") and value}
    for key, neutral in (("factor", 1.0), ("offset", 0.0)):
        if base.get(key, neutral) != neutral:
            attrs[key] = repr(float(base[key]))
    return _SSC.Unit(_SSC.BaseUnit(**attrs), name=name)


def _experiment(experiment: Experiment) -> etree._Element:
    attrs = {
        key: repr(float(value))
        for key, value in (("startTime", experiment.start), ("stopTime", experiment.stop))
        if value is not None
    }
    annotations = []
    if experiment.step is not None:
        step = repr(float(experiment.step))
        annotations = [
            _SSC.Annotation(_FSI.CouplingStep(value=step), type=STEP_TYPE),
            _SSC.Annotation(_OSP.Algorithm(_OSP.FixedStepAlgorithm(baseStepSize=step)), type=OSP_TYPE),
        ]
    return _SSD.DefaultExperiment(*([_SSD.Annotations(*annotations)] if annotations else []), **attrs)


def _ssv(component: Component) -> etree._Element:
    return _SSV.ParameterSet(
        _SSV.Parameters(*(_parameter(p) for p in component.parameters)), version=VERSION, name=component.name
    )


def _parameter(parameter: Parameter) -> etree._Element:
    value = parameter.value
    if parameter.type == "Real":
        text = repr(float(value))
    elif parameter.type == "Boolean":
        text = "true" if value else "false"
    else:
        text = str(value)
    attrs = {"value": text}
    if parameter.unit and parameter.type == "Real":
        attrs["unit"] = parameter.unit
    return _SSV.Parameter(getattr(_SSV, parameter.type)(**attrs), name=parameter.name)
