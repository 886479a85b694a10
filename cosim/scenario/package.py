"""A scene from an SSP package: ``cosim run system.ssp``, or a scenario that names one.

A scenario mapping with the key ``system`` names a package (:mod:`cosim.ssp`): ``system:
system.ssp``, or ``system: {package: system.ssp, fluid: <component>, structure: <component>}``.
:func:`expand_system` replaces the key by the scene the package describes, merged with the
scenario's other keys; ``--set`` overrides then apply to the merged mapping as to any scenario.

- **Stated by the package** (its SSP elements; a scenario key saying otherwise is refused, naming
  both): ``start_time``, ``end_time`` (``ssd:DefaultExperiment``), ``coupling.step`` (the project's
  annotation, else libcosim's fixed step), the ``fluid`` section (the fluid component's ``config``,
  :func:`.fluid_options.fluid_section_of_config`), ``coupling.wall_motion`` (its ``wall_motion``),
  ``structure.fmu`` (``builtin`` or a project FMU's name when the component's FMU is one the project
  builds: the run uses the build of the current sources, warning when the package's was built from
  others; any other FMU: the component's file), the structure's parameters and the
  values of its effects (a parameter an effect's role maps goes to the effect), and the
  ``connections`` with their factors and offsets.
- **Suggested by the package** (the project's scene annotation: coupling, output, piston, the
  structure's roles, parameter names, energies, which effects are named): the scenario's keys win.
- **The parts**: the fluid component is the scenario's ``system.fluid``, else the annotation's,
  else the one whose FMU is the project's fluid; the structure likewise, else the other component.

Everything else (a strategy, the output) comes from the scenario or the defaults. A package the
project exported reads back as the scene it was exported from (the same resolved scenario).
"""

from __future__ import annotations

import copy
import json
import logging
import os
from pathlib import Path
from typing import Any, Mapping

from fmus.build import content_hash
from fmus.model_description import guid_for
from fmus.specs import SPECS

from .. import key_path
from ..errors import ScenarioError
from ..fmi import FMU
from ..scene import PARAMETER_ROLES, STRUCTURE_EFFECTS
from ..ssp import Component, Parameter, SceneAnnotation, SystemStructure, is_package_path, read_fmus, read_package
from ..ssp.model import Origin
from .fluid_options import fluid_section_of_config
from .schema import BUILTIN_STRUCTURE, BUILTIN_STRUCTURE_VARIABLES, CONNECTION_TARGETS, FLUID_INPUTS, FLUID_OUTPUTS

log = logging.getLogger(__name__)

FLUID_FMU, STRUCTURE_FMU = "fsi_fluid", "fsi_structure"
#: how the project's FMUs name their generation tool (fmus.build)
GENERATION_TOOL = "fsi-fmi"
#: the fluid component's parameters a package may set: the rest belong to the master running it
FLUID_PARAMETERS = ("config", "wall_motion")
_SYSTEM_KEYS = ("package", "fluid", "structure")

__all__ = ["expand_system", "is_package_path"]


def expand_system(data: Any, base_dir: str | os.PathLike[str] | None) -> Any:
    """``data`` with its ``system`` key replaced by the package's scene (see the module docstring)."""
    if not isinstance(data, dict) or "system" not in data:
        return data
    package, chosen = _system_key(data["system"], Path(base_dir) if base_dir is not None else Path.cwd())
    system = read_package(package)
    given = {key: value for key, value in data.items() if key != "system"}
    scene = _Scene(system, read_fmus(system), chosen, given)
    stated, suggested = scene.build()
    problems = scene.problems + _conflicts(stated, given, scene.origins, ())
    if problems:
        raise ScenarioError(problems, system.source)
    return _merged(_merged(suggested, given), stated)


def _system_key(value: Any, base_dir: Path) -> tuple[Path, dict[str, str | None]]:
    where = "system"
    if isinstance(value, str):
        value = {"package": value}
    if not isinstance(value, dict) or not isinstance(value.get("package"), str):
        raise ScenarioError(
            [
                f"{where} = {value!r}: allowed: the path of an SSP package (.ssp, .ssd or a folder), "
                "or {package: <path>, fluid: <component>, structure: <component>}"
            ],
            where,
        )
    unknown = [key for key in value if key not in _SYSTEM_KEYS]
    if unknown:
        raise ScenarioError([f"{where}.{unknown[0]}: unknown key; allowed: {', '.join(_SYSTEM_KEYS)}"], where)
    path = Path(value["package"]).expanduser()
    path = path if path.is_absolute() else (base_dir / path)
    if not is_package_path(path):
        raise ScenarioError(
            [
                f"{where}.package = {value['package']!r}: not an SSP package; allowed: an .ssp archive, "
                "an .ssd file or a folder holding SystemStructure.ssd"
            ],
            where,
        )
    return path, {key: value.get(key) for key in ("fluid", "structure")}


def _merged(base: Any, top: Any) -> Any:
    """``top`` over ``base``, mappings merged key by key."""
    if isinstance(base, Mapping) and isinstance(top, Mapping):
        out = {key: copy.deepcopy(value) for key, value in base.items()}
        for key, value in top.items():
            out[key] = _merged(out[key], value) if key in out else copy.deepcopy(value)
        return out
    return copy.deepcopy(top)


def _conflicts(stated: Any, given: Any, origins: Mapping[tuple[str, ...], str], path: tuple[str, ...]) -> list[str]:
    """A key of the scenario that contradicts what the package states (a toggle naming an effect does not)."""
    if isinstance(stated, Mapping) and isinstance(given, Mapping):
        return [
            problem
            for key in stated
            if key in given
            for problem in _conflicts(stated[key], given[key], origins, path + (key,))
        ]
    if isinstance(stated, Mapping) and given in (True, {}):
        return []
    if given == stated:
        return []
    dotted = key_path.format_path(path)
    where = next((origins[path[:n]] for n in range(len(path), 0, -1) if path[:n] in origins), "the package")
    return [
        f"{dotted}: the scenario gives {given!r}, the package states {stated!r} ({where}); allowed: the package's "
        f"value or no such key (--set {dotted}=... changes it for a run)"
    ]


def _project_fmu(fmu: FMU, component: Component) -> str | None:
    """The name of the project FMU ``fmu`` is (one ``fmus.build`` built), else None.

    The run uses the project's build of the current sources, as it does for a scenario naming it;
    a package carrying a build of other sources is warned about (its GUID names its sources).
    """
    tool = fmu.model_description.generationTool or ""
    if fmu.name not in SPECS or not tool.startswith(GENERATION_TOOL):
        return None
    if fmu.guid != guid_for(content_hash(fmu.name)):
        log.warning(
            "%s: its FMU %s was built from other sources than this checkout's (GUID %s); the run uses the "
            "project's build of the current sources with the package's parameters",
            component.origin,
            fmu.name,
            fmu.guid,
        )
    return fmu.name


class _Scene:
    """The stated and the suggested mapping of a package's scene, with the origin of each stated key."""

    def __init__(
        self,
        system: SystemStructure,
        fmus: Mapping[str, FMU],
        chosen: Mapping[str, str | None],
        given: Mapping[str, Any],
    ) -> None:
        self.system, self.fmus, self.chosen, self.given = system, fmus, chosen, given
        self.scene = system.scene
        self.settings: dict[str, Any] = copy.deepcopy(dict(self.scene.settings)) if self.scene is not None else {}
        self.problems: list[str] = []
        self.origins: dict[tuple[str, ...], str] = {}

    def state(self, stated: dict[str, Any], path: tuple[str, ...], value: Any, origin: object) -> None:
        node = stated
        for key in path[:-1]:
            node = node.setdefault(key, {})
        node[path[-1]] = value
        self.origins[path] = str(origin)

    def build(self) -> tuple[dict[str, Any], dict[str, Any]]:
        stated: dict[str, Any] = {}
        suggested = self.settings
        fluid, structure = self.parts()
        experiment = self.system.experiment
        for key, value in (("start_time", experiment.start), ("end_time", experiment.stop)):
            if value is not None:
                self.state(stated, (key,), value, experiment.origin)
        if experiment.step is not None:
            self.state(stated, ("coupling", "step"), experiment.step, experiment.origin)
        if fluid is not None:
            self.fluid(stated, fluid)
        roles: dict[str, str] = {}
        if structure is not None:
            roles = self.structure(stated, suggested, structure)
        if fluid is not None:
            self.connections(stated, fluid, structure, roles)
            self.piston(stated, suggested)
        suggested.setdefault("name", self.system.name)
        return stated, suggested

    # -- the parts ---------------------------------------------------------------------------------

    def parts(self) -> tuple[Component | None, Component | None]:
        components = {c.name: c for c in self.system.components}
        annotation = self.scene or SceneAnnotation()
        fluid = (
            self.chosen["fluid"]
            or annotation.fluid
            or next((name for name, fmu in self.fmus.items() if fmu.name == FLUID_FMU), None)
        )
        others = [name for name in components if name != fluid]
        structure = self.chosen["structure"] or annotation.structure or (others[0] if len(others) == 1 else None)
        for part, name in (("fluid", fluid), ("structure", structure)):
            if name is not None and name not in components:
                self.problems.append(
                    f"{self.system.source}: the {part} component {name!r} does not exist; its "
                    f"components: {', '.join(components)}"
                )
                return None, None
        if fluid is None:
            self.problems.append(
                f"{self.system.source}: no fluid component: no component's FMU is the project's "
                f"{FLUID_FMU}; allowed: name it (system.fluid)"
            )
        extra = [name for name in components if name not in (fluid, structure)]
        if extra:
            self.problems.append(
                f"{self.system.source}: components {', '.join(extra)} have no part in the scene; "
                "allowed: one fluid and at most one structure (name them: system.fluid, "
                "system.structure)"
            )
        return (components.get(fluid) if fluid else None), (components.get(structure) if structure else None)

    def fluid(self, stated: dict[str, Any], component: Component) -> None:
        fmu = self.fmus[component.name]
        if _project_fmu(fmu, component) != FLUID_FMU:
            self.problems.append(
                f"{component.origin}: its FMU is '{fmu.name}'; allowed as the fluid: the project's "
                f"{FLUID_FMU} (its config parameter is the scene's fluid section)"
            )
            return
        for parameter in component.parameters:
            if parameter.name not in FLUID_PARAMETERS:
                self.problems.append(
                    f"{parameter.origin}: set by the master running the package (cosim run sets it "
                    f"from output.snapshot_times); allowed: {', '.join(FLUID_PARAMETERS)}"
                )
            elif parameter.name == "wall_motion":
                self.state(stated, ("coupling", "wall_motion"), parameter.value, parameter.origin)
            else:
                self.fluid_config(stated, parameter)

    def fluid_config(self, stated: dict[str, Any], parameter: Parameter) -> None:
        try:
            config = json.loads(parameter.value)
        except json.JSONDecodeError as exc:
            self.problems.append(
                f"{parameter.origin}: not JSON ({exc}); allowed: the JSON object fluid.FluidConfig.from_mapping reads"
            )
            return
        section, problems = fluid_section_of_config(config if isinstance(config, dict) else {})
        self.problems += [f"{parameter.origin}: {p}" for p in problems]
        if section:
            self.state(stated, ("fluid",), section, parameter.origin)

    def structure(self, stated: dict[str, Any], suggested: dict[str, Any], component: Component) -> dict[str, str]:
        fmu = self.fmus[component.name]
        project = _project_fmu(fmu, component)
        name = (BUILTIN_STRUCTURE if project == STRUCTURE_FMU else project) if project else str(component.path)
        self.state(stated, ("structure", "fmu"), name, component.origin)
        given_structure = self.given.get("structure")
        given = given_structure if isinstance(given_structure, dict) else {}
        settings = suggested.setdefault("structure", {})
        roles = dict(BUILTIN_STRUCTURE_VARIABLES) if name == BUILTIN_STRUCTURE else {}
        roles.update(self.scene.roles if self.scene is not None else {})
        roles.update(given.get("variables") or {})
        settings["variables"] = {**settings.get("variables", {}), **roles}
        names = (
            {role: role for role in PARAMETER_ROLES}
            if name == BUILTIN_STRUCTURE
            else {**settings.get("parameter_names", {}), **(given.get("parameter_names") or {})}
        )
        self.effects(stated, component, names, {**settings.get("effects", {}), **(given.get("effects") or {})})
        return roles

    def effects(
        self, stated: dict[str, Any], component: Component, names: Mapping[str, str], named: Mapping[str, Any]
    ) -> None:
        values = component.parameter_values()
        origins = {p.name: p.origin for p in component.parameters}
        used: set[str] = set()
        for effect, cls in STRUCTURE_EFFECTS.items():
            found = {option: values[names[role]] for option, role in cls.roles.items() if names.get(role) in values}
            used |= {names[role] for role in cls.roles.values() if names.get(role) in values}
            nonzero = any(value != 0 for value in found.values())
            off = effect in named and named[effect] in (None, False)
            if off and nonzero:
                self.problems.append(
                    f"structure.effects.{effect}: off in the scenario, but the package sets "
                    f"{', '.join(f'{k} = {v!r}' for k, v in found.items())} "
                    f"({origins[names[cls.roles[next(iter(found))]]]}); allowed: name the effect"
                )
            if (effect in named and not off) or nonzero:
                for option, value in found.items():
                    self.state(
                        stated, ("structure", "effects", effect, option), value, origins[names[cls.roles[option]]]
                    )
                stated.setdefault("structure", {}).setdefault("effects", {}).setdefault(effect, {})
        stated.setdefault("structure", {}).setdefault("effects", {})
        rest = {p.name: p.value for p in component.parameters if p.name not in used}
        self.state(stated, ("structure", "parameters"), rest, component.origin)

    # -- the interface -------------------------------------------------------------------------------

    def connections(
        self, stated: dict[str, Any], fluid: Component, structure: Component | None, roles: Mapping[str, str]
    ) -> None:
        role_of: dict[tuple[str | None, str], str] = {
            ("structure", connector): role for role, connector in roles.items() if connector
        }
        side = {fluid.name: "fluid"}
        if structure is not None:
            side[structure.name] = "structure"
        rows: dict[str, tuple[dict[str, Any], Origin | None]] = {}
        for connection in self.system.connections:
            ends = []
            for element, connector in (
                (connection.start_element, connection.start_connector),
                (connection.end_element, connection.end_connector),
            ):
                part = side.get(element)
                role = connector if part == "fluid" else role_of.get((part, connector))
                ends.append(f"{part}.{role}" if part and role else None)
            source, target = ends
            fluid_roles = FLUID_INPUTS + FLUID_OUTPUTS
            if target not in CONNECTION_TARGETS or source not in CONNECTION_TARGETS[target]:
                allowed = "; ".join(f"{s} -> {t}" for t, sources in CONNECTION_TARGETS.items() for s in sources)
                self.problems.append(
                    f"{connection.origin}: is not one of the piston's connections (the fluid's "
                    f"{', '.join(fluid_roles)}; the structure's roles {roles or 'none'}); "
                    f"allowed: {allowed}"
                )
                continue
            rows[target] = (
                {"from": source, "to": target, "factor": connection.factor, "offset": connection.offset},
                connection.origin,
            )
        if rows:
            ordered = [rows[target] for target in CONNECTION_TARGETS if target in rows]
            self.state(stated, ("connections",), [row for row, _ in ordered], ordered[0][1])

    def piston(self, stated: dict[str, Any], suggested: dict[str, Any]) -> None:
        """The piston's area and ambient pressure from the connections, when the annotation does not say."""
        connections = {row["to"]: row for row in stated.get("connections", [])}
        force = connections.get("structure.force")
        if "piston" in suggested or force is None or force["factor"] == 0 or "fluid" not in stated:
            return
        fluid = stated["fluid"]
        sign = -1.0 if fluid["left"] == "piston" else 1.0
        axis = connections.get("fluid.wall_displacement", {"factor": 1.0})["factor"] or 1.0
        suggested["piston"] = {
            "area": force["factor"] / (sign * axis),
            "ambient_pressure": -force["offset"] / force["factor"],
        }
