"""The project's SSP annotations: what a package needs to be read back as a scene.

SSP states components, connectors, connections and parameter values; it does not say which
component is the gas and which the structure, which connector is the piston force, what the
coupling step is, nor how the master couples (strategy, guard, output). Two annotations of the
project's own namespace (:data:`NAMESPACE`) carry that; other tools skip them (SSP 1.0 lets a
tool ignore annotations of types it does not know):

- on ``ssd:DefaultExperiment`` (type :data:`STEP_TYPE`): ``<fsi:CouplingStep value="1e-05"/>``,
  the communication step; next to it the step as libcosim's own annotation (:data:`OSP_TYPE`,
  ``osp:FixedStepAlgorithm baseStepSize``), so libcosim runs the package at that step unasked;
- on ``ssd:SystemStructureDescription`` (type :data:`SCENE_TYPE`): ``<fsi:Scene fluid="..."
  structure="...">`` with one ``<fsi:Role name="force" connector="F"/>`` per structure role and
  ``<fsi:Settings>``, a JSON object of the scenario keys no SSP element states (the keys a
  scenario file holds: ``coupling`` without ``step`` and ``wall_motion``, ``output``, ``piston``,
  the structure's ``parameter_names``, ``energies``, the names of its effects, ...).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Mapping

if TYPE_CHECKING:
    from lxml import etree
    from lxml.builder import ElementMaker

NAMESPACE = "urn:fsi-fmi:ssp:scene:1"
SCENE_TYPE = "fsi-fmi.scene"
STEP_TYPE = "fsi-fmi.coupling"
#: libcosim's annotation of its fixed-step algorithm (read from ssd:DefaultExperiment)
OSP_TYPE = "com.opensimulationplatform"
OSP_NAMESPACE = "http://opensimulationplatform.com/SSP/OSPAnnotations"


class AnnotationError(ValueError):
    """The project's annotation is malformed; the message names the element and what is allowed."""


@dataclass(frozen=True)
class SceneAnnotation:
    """Which component plays which part, and the scenario keys no SSP element states."""

    fluid: str | None = None  #: the fluid component's name
    structure: str | None = None  #: the structure component's name
    roles: Mapping[str, str] = field(default_factory=dict)  #: structure role -> its connector
    settings: Mapping[str, Any] = field(default_factory=dict)  #: scenario keys (a scenario file's shape)

    def write(self, maker: ElementMaker) -> etree._Element:
        """The ``fsi:Scene`` element (``maker`` is an ``lxml.builder.ElementMaker`` for :data:`NAMESPACE`)."""
        attrs = {key: value for key, value in (("fluid", self.fluid), ("structure", self.structure)) if value}
        children = [maker.Role(name=role, connector=connector) for role, connector in self.roles.items()]
        children.append(maker.Settings(json.dumps(self.settings, sort_keys=True, allow_nan=False)))
        return maker.Scene(*children, **attrs)

    @classmethod
    def read(cls, element: etree._Element, where: str) -> SceneAnnotation:
        """From an ``fsi:Scene`` element; ``where`` names it in messages."""
        q = f"{{{NAMESPACE}}}"
        if element.tag != f"{q}Scene":
            raise AnnotationError(
                f"{where}: <{element.tag}> is not allowed in an annotation of type {SCENE_TYPE!r}: "
                f"allowed is one <Scene> of the namespace {NAMESPACE}"
            )
        roles: dict[str, str] = {}
        for role in element.iterfind(f"{q}Role"):
            name, connector = role.get("name"), role.get("connector")
            if not name or not connector:
                raise AnnotationError(
                    f"{where}: <Role> line {role.sourceline} needs both attributes name (a "
                    "structure role: force, displacement, velocity, acceleration) and connector"
                )
            roles[name] = connector
        settings_elements = list(element.iterfind(f"{q}Settings"))
        settings: dict[str, Any] = {}
        if settings_elements:
            text = settings_elements[0].text or "{}"
            try:
                settings = json.loads(text)
            except json.JSONDecodeError as exc:
                raise AnnotationError(
                    f"{where}: <Settings> line {settings_elements[0].sourceline} is not JSON "
                    f"({exc}); allowed: a JSON object of scenario keys"
                ) from None
            if not isinstance(settings, dict):
                raise AnnotationError(
                    f"{where}: <Settings> holds a JSON {type(settings).__name__}; allowed: a JSON "
                    "object of scenario keys"
                )
        return cls(element.get("fluid"), element.get("structure"), roles, settings)


def coupling_step(element: etree._Element, where: str) -> float:
    """The step of an ``fsi:CouplingStep`` element."""
    try:
        value = float(element.get("value"))
    except (TypeError, ValueError):
        value = None
    if element.tag != f"{{{NAMESPACE}}}CouplingStep" or value is None or not value > 0.0:
        raise AnnotationError(
            f'{where}: allowed in an annotation of type {STEP_TYPE!r} is <CouplingStep value="H"/> '
            f"of the namespace {NAMESPACE}, H > 0 in seconds"
        )
    return value


def osp_base_step(element: etree._Element) -> float | None:
    """``baseStepSize`` of libcosim's ``osp:Algorithm/osp:FixedStepAlgorithm`` (None: none given)."""
    found = (
        element.find(f"{{{OSP_NAMESPACE}}}FixedStepAlgorithm")
        if element.tag == f"{{{OSP_NAMESPACE}}}Algorithm"
        else None
    )
    try:
        return float(found.get("baseStepSize")) if found is not None else None
    except (TypeError, ValueError):
        return None
