"""A system checked against its FMUs: connectors, parameter values and the units along connections.

Each component's FMU is read (:class:`cosim.fmi.FMU`) and every problem is listed at once, naming
the element that states it and what is allowed:

- a connector names a variable of its FMU, of the causality its kind says and of its type; a unit
  it states is the variable's (an FMU that declares none takes the connector's);
- a parameter value names a variable the FMU lets a master set (a parameter or an input), of its
  type and, when both state one, its unit;
- an input is fed by one connection at most, and both ends of a connection carry the same unit
  (the same name, or definitions with equal SI exponents, factor and offset) unless the connection
  says ``suppressUnitConversion="true"``: its linear transformation then states the conversion
  (the piston's force ``F = -A (p - p_ambient)`` maps Pa to N that way). Units are never converted.
"""

from __future__ import annotations

import difflib
from typing import Mapping

from ..errors import CosimError, ScenarioError
from ..fmi import FMU
from ..fmi.description import BASE_UNIT_EXPONENTS, Variable
from .model import Component, Connector, Origin, Parameter, SystemStructure, master_type

_SETTABLE = ("parameter", "input")


def read_fmus(system: SystemStructure) -> dict[str, FMU]:
    """Each component's FMU, checked against what the system says of it; raise with every problem."""
    problems: list[str] = []
    fmus: dict[str, FMU] = {}
    for component in system.components:
        if component.path is None:  # read_package refuses such a package: a system built otherwise
            problems.append(f"{component.origin or component.name}: no FMU file for source {component.source!r}")
            continue
        try:
            fmus[component.name] = FMU(component.path, runnable=False)
        except CosimError as exc:
            problems.append(f"{component.origin}: {exc}")
    for component in system.components:
        fmu = fmus.get(component.name)
        if fmu is not None:
            problems += _connector_problems(component, fmu) + _parameter_problems(component, fmu)
    if not problems:
        problems += _connection_problems(system, fmus)
    if problems:
        raise ScenarioError(problems, system.source)
    return fmus


def _variable(fmu: FMU, name: str, origin: Origin | None, what: str, problems: list[str]) -> Variable | None:
    var = fmu.variables.get(name)
    if var is None:
        near = difflib.get_close_matches(name, list(fmu.variables), n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        problems.append(
            f"{origin}: FMU '{fmu.name}' ({fmu.path.name}) has no variable {name!r}{hint}; allowed: its {what}"
        )
    return var


def _typed_problems(item: Connector | Parameter, var: Variable, fmu: FMU, what: str) -> list[str]:
    """A connector's or a parameter value's type and unit against the FMU variable it names."""
    declared = master_type(var.fmi_type or var.type)
    if item.type is not None and item.type != declared:
        return [
            f"{item.origin}: {what} {item.type} but {fmu.name}.{var.name} is {var.fmi_type or var.type}; "
            f"allowed: {declared}"
        ]
    if item.unit and var.unit and item.unit != var.unit:
        return [
            f"{item.origin}: unit = {item.unit!r} but {fmu.name}.{var.name} is in {var.unit!r}; allowed: unit "
            f"{var.unit!r} (the FMU's)"
        ]
    return []


def _connector_problems(component: Component, fmu: FMU) -> list[str]:
    problems: list[str] = []
    for connector in component.connectors:
        names = ", ".join(fmu.names(connector.kind)) or "none"
        var = _variable(fmu, connector.name, connector.origin, f"{connector.kind}s: {names}", problems)
        if var is None:
            continue
        if var.causality != connector.kind:
            problems.append(
                f"{connector.origin}: kind = {connector.kind!r} but {fmu.name}.{var.name} is a "
                f"{var.causality}; allowed: kind {var.causality!r}"
            )
        problems += _typed_problems(connector, var, fmu, "type")
    return problems


def _parameter_problems(component: Component, fmu: FMU) -> list[str]:
    problems: list[str] = []
    settable = [n for n, v in fmu.variables.items() if v.causality in _SETTABLE]
    for parameter in component.parameters:
        var = _variable(
            fmu, parameter.name, parameter.origin, f"parameters and inputs: {', '.join(settable)}", problems
        )
        if var is None:
            continue
        if var.causality not in _SETTABLE:
            problems.append(
                f"{parameter.origin}: {fmu.name}.{var.name} is a {var.causality}, which a master cannot "
                f"set; allowed: {', '.join(settable)}"
            )
        else:
            problems += _typed_problems(parameter, var, fmu, "a value of type")
    return problems


def _unit(system: SystemStructure, fmus: Mapping[str, FMU], element: str, connector_name: str) -> str:
    # read_package refuses a connection between connectors that do not exist
    component = system.component(element)
    assert component is not None, f"no component {element!r}"
    connector = component.connector(connector_name)
    assert connector is not None, f"no connector {element}.{connector_name}"
    var = fmus[element].variables.get(connector_name)
    return connector.unit or (var.unit if var is not None else "") or ""


def _definition(
    system: SystemStructure, fmus: Mapping[str, FMU], element: str, unit: str
) -> Mapping[str, float] | None:
    return system.units.get(unit) or fmus[element].unit_definitions.get(unit)


def _same_unit(system: SystemStructure, fmus: Mapping[str, FMU], start: tuple[str, str], end: tuple[str, str]) -> bool:
    (start_element, a), (end_element, b) = start, end
    if not a or not b or a == b:
        return True
    da, db = _definition(system, fmus, start_element, a), _definition(system, fmus, end_element, b)
    return da is not None and db is not None and _in_si(da) == _in_si(db)


def _in_si(definition: Mapping[str, float]) -> tuple[float, ...]:
    """A unit definition as (SI exponents..., factor, offset), the defaults filled in."""
    return tuple(float(definition.get(k, 0.0)) for k in BASE_UNIT_EXPONENTS) + (
        float(definition.get("factor", 1.0)),
        float(definition.get("offset", 0.0)),
    )


def _connection_problems(system: SystemStructure, fmus: Mapping[str, FMU]) -> list[str]:
    problems: list[str] = []
    fed: dict[str, str] = {}
    for connection in system.connections:
        if connection.end in fed:
            problems.append(
                f"{connection.origin}: {connection.end} is already fed by {fed[connection.end]}; allowed: "
                "one connection into an input"
            )
        fed[connection.end] = connection.start
        start = (connection.start_element, _unit(system, fmus, connection.start_element, connection.start_connector))
        end = (connection.end_element, _unit(system, fmus, connection.end_element, connection.end_connector))
        if not connection.suppress_unit_conversion and not _same_unit(system, fmus, start, end):
            problems.append(
                f"{connection.origin}: connects {start[1]!r} to {end[1]!r}; units are not converted: "
                'allowed: the same unit at both ends, or suppressUnitConversion="true" with the '
                "conversion stated by the LinearTransformation"
            )
    return problems
