"""A run plan as an SSP 1.0 system: the scene other masters (libcosim, FMPy, ...) can run.

:func:`system_of_plan` takes a :class:`cosim.plan.RunPlan` (built with ``build=True``: the FMUs
exist) and states the scene in SSP's terms:

- one component per FMU (``fluid``, ``structure``), with a connector for each of its inputs and
  outputs (the FMU's type and unit) and a parameter set holding every parameter the plan sets:
  the fluid's ``config`` (the gas, its resolution and effects) and ``wall_motion``, the
  structure's parameters and the values of its effects;
- the three connections of the piston with their factor and offset as SSP linear
  transformations, ``F = s a A (p - p_ambient)``, ``wall = a (q - r)``, ``wall velocity = a q̇``
  (``suppressUnitConversion`` where the units differ: the factor states the conversion, Pa to N);
- the default experiment (start, stop) with the coupling step (the project's annotation and
  libcosim's fixed-step algorithm);
- the scene annotation (:mod:`.annotation`): the components' parts, the structure's roles and
  the scenario keys no SSP element states, so the package reads back as the same scene.

The fluid's snapshot parameters are left unset: they name a file the run writes, which belongs to
the master that runs the package (``cosim run`` sets them from ``output.snapshot_times``).
Coupling modes other than ``two_way`` change what the FMUs are given outside the FMUs and their
connections, so a piston scene is exported in ``two_way`` only; a rigid tube is the fluid alone.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping, Protocol, Sequence

from ..errors import CosimError
from ..fmi import FMU
from ..scene import STRUCTURE_EFFECTS
from .annotation import SceneAnnotation
from .model import TYPES, Component, Connection, Connector, Experiment, Parameter, SystemStructure, master_type
from .schemas import RESOURCES
from .write import write_package

FLUID, STRUCTURE = "fluid", "structure"
#: the fluid FMU's parameters that belong to the master running it (a file it writes)
MASTER_PARAMETERS = ("snapshot_times", "snapshot_file")
#: the scenario keys the SSP elements state: left out of the annotation's settings
STATED = ("start_time", "end_time", "fluid", "connections")
STATED_COUPLING = ("step", "wall_motion")
STATED_STRUCTURE = ("fmu", "variables", "parameters")


class Side(Protocol):
    """What the export reads of a side of a plan (:class:`cosim.plan.SidePlan`): its FMU and parameters."""

    @property
    def fmu(self) -> FMU: ...
    @property
    def parameters(self) -> Mapping[str, Any]: ...


class PlanView(Protocol):
    """What the export reads of a plan (:class:`cosim.plan.Plan`, a layer above this package)."""

    @property
    def scenario(self) -> Any: ...  # a cosim.scenario.Scenario: a layer above, so typed by its use
    @property
    def fluid(self) -> Side: ...
    @property
    def structure(self) -> Side | None: ...


def export_plan(plan: PlanView, out: str | os.PathLike[str], overwrite: bool = False) -> Path:
    """Write ``plan``'s scene as the SSP package ``out`` (see the module docstring)."""
    return write_package(system_of_plan(plan), out, overwrite)


def system_of_plan(plan: PlanView) -> SystemStructure:
    scenario = plan.scenario
    mode = scenario.coupling.mode
    if scenario.interface is not None and (not mode.needs_structure or not mode.moves_wall):
        raise CosimError(
            f"cannot export {scenario.source}: coupling.mode {mode.name!r} is not expressed by FMUs and "
            "connections (the master holds the wall or leaves the structure out); allowed: two_way, or "
            "a tube with fixed ends (the fluid alone)"
        )
    if scenario.fluid.dimension != 1:
        raise CosimError(
            f"cannot export {scenario.source}: fluid.dimension {scenario.fluid.dimension} is not read "
            "back from a package (its fluid component must be the project's fsi_fluid, whose config "
            "is the scene's fluid section); allowed: fluid.dimension 1"
        )
    sides: list[tuple[str, Side]] = [(FLUID, plan.fluid)]
    if plan.structure is not None:
        sides.append((STRUCTURE, plan.structure))
    sources = _sources(sides)
    components: list[Component] = []
    units: dict[str, Mapping[str, float]] = {}
    for name, side in sides:
        fmu = side.fmu
        connectors = tuple(
            Connector(v.name, v.causality, master_type(v.fmi_type or v.type), v.unit or None)
            for v in fmu.variables.values()
            if v.causality in ("input", "output") and master_type(v.fmi_type or v.type) in TYPES
        )
        parameters = tuple(
            _parameter(fmu, key, value)
            for key, value in side.parameters.items()
            if not (name == FLUID and key in MASTER_PARAMETERS)
        )
        for item in connectors + parameters:
            if item.unit and item.unit in fmu.unit_definitions:
                units[item.unit] = fmu.unit_definitions[item.unit]
        components.append(Component(name, sources[name], connectors, parameters, fmu.path))
    timing = scenario.timing
    return SystemStructure(
        name=scenario.name,
        description=scenario.mapping().get("description", ""),
        components=tuple(components),
        connections=_connections(scenario, sides),
        experiment=Experiment(timing.t0, timing.t1, timing.H),
        units=units,
        scene=_scene(scenario),
    )


def _sources(sides: Sequence[tuple[str, Side]]) -> dict[str, str]:
    """``resources/<FMU file>`` per component (prefixed by the component when two files share a name)."""
    names = [side.fmu.path.name for _, side in sides]
    return {
        label: f"{RESOURCES}/{name if names.count(name) == 1 else f'{label}_{name}'}"
        for (label, _), name in zip(sides, names)
    }


def _parameter(fmu: FMU, name: str, value: Any) -> Parameter:
    var = fmu.variables[name]
    return Parameter(name, master_type(var.fmi_type or var.type), value, var.unit or None)


def _connections(scenario: Any, sides: Sequence[tuple[str, Side]]) -> tuple[Connection, ...]:
    interface = scenario.interface
    if interface is None or len(sides) < 2:
        return ()
    fluid, structure = dict(sides)[FLUID].fmu, dict(sides)[STRUCTURE].fmu
    roles = scenario.structure.variables
    links = [
        ((FLUID, "wall_pressure"), (STRUCTURE, roles["force"]), interface.force),
        ((STRUCTURE, roles["displacement"]), (FLUID, "wall_displacement"), interface.wall_displacement),
        ((STRUCTURE, roles["velocity"]), (FLUID, "wall_velocity"), interface.wall_velocity),
    ]
    fmus = {FLUID: fluid, STRUCTURE: structure}
    out: list[Connection] = []
    for (a, a_var), (b, b_var), transform in links:
        ua, ub = fmus[a].variables[a_var].unit, fmus[b].variables[b_var].unit
        out.append(
            Connection(
                a,
                a_var,
                b,
                b_var,
                float(transform.factor),
                float(transform.offset),
                suppress_unit_conversion=bool(ua and ub and ua != ub),
            )
        )
    return tuple(out)


def _scene(scenario: Any) -> SceneAnnotation:
    settings = scenario.mapping()
    for key in STATED:
        settings.pop(key, None)
    for key in STATED_COUPLING:
        settings["coupling"].pop(key, None)
    structure = settings.get("structure")
    roles: dict[str, str] = {}
    if structure is not None:
        roles = {role: name for role, name in structure["variables"].items() if name}
        for key in STATED_STRUCTURE:
            structure.pop(key, None)
        written = {(row.effect, row.role) for row in scenario.structure.parameter_roles if row.fmu_name is not None}
        structure["effects"] = {
            effect: {
                option: value for option, value in params.items() if (effect, _role(effect, option)) not in written
            }
            for effect, params in structure["effects"].items()
        }
    return SceneAnnotation(
        fluid=FLUID, structure=STRUCTURE if structure is not None else None, roles=roles, settings=settings
    )


def _role(effect: str, option: str) -> str:
    return STRUCTURE_EFFECTS[effect].roles[option]
