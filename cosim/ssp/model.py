"""An SSP 1.0 system as plain values: what :mod:`.read` gives and :mod:`.write` takes.

One system (``ssd:System``) of FMU components, no sub-systems: the components with their
connectors and parameter values (``ssv:ParameterSet``), the connections with their linear
transformations, the default experiment, the units used, and the scene annotation of this project
(:mod:`.annotation`). Every value knows where it was written (:attr:`Origin`), so a problem names
the file and the element.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from .annotation import SceneAnnotation

#: the SSP types (ssc:Real, ssv:Real, ...) a connector or a parameter value may have
TYPES = ("Real", "Integer", "Boolean", "String")


def master_type(fmi_type: str) -> str:
    """An FMI 2.0 or 3.0 variable type as SSP's (``Float64`` -> ``Real``, ``Int32`` -> ``Integer``)."""
    if fmi_type in ("Real", "Float32", "Float64"):
        return "Real"
    if fmi_type.startswith(("Int", "UInt")):
        return "Integer"
    return fmi_type


@dataclass(frozen=True)
class Origin:
    """Where a value is written: the package, the file in it, the line and the element."""

    package: str
    member: str
    line: int | None
    element: str

    def __str__(self) -> str:
        line = f" line {self.line}" if self.line else ""
        return f"{self.package}: {self.member}{line}: {self.element}"


@dataclass(frozen=True)
class Connector:
    name: str
    kind: str  #: input | output | parameter | calculatedParameter
    type: str | None  #: Real | Integer | Boolean | String; None: the connector declares no type
    unit: str | None
    origin: Origin | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Parameter:
    name: str
    type: str
    value: Any  #: float, int, bool or str
    unit: str | None = None
    origin: Origin | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Component:
    """An FMU component: ``source`` as written (``resources/x.fmu``), ``path`` the file on disk."""

    name: str
    source: str
    connectors: tuple[Connector, ...]
    parameters: tuple[Parameter, ...] = ()
    path: Path | None = field(default=None, compare=False)
    origin: Origin | None = field(default=None, compare=False)

    def connector(self, name: str) -> Connector | None:
        return next((c for c in self.connectors if c.name == name), None)

    def parameter_values(self) -> dict[str, Any]:
        return {p.name: p.value for p in self.parameters}


@dataclass(frozen=True)
class Connection:
    """``end = factor * start + offset`` (``ssc:LinearTransformation``; none: factor 1, offset 0)."""

    start_element: str
    start_connector: str
    end_element: str
    end_connector: str
    factor: float = 1.0
    offset: float = 0.0
    suppress_unit_conversion: bool = False
    origin: Origin | None = field(default=None, compare=False)

    @property
    def start(self) -> str:
        return f"{self.start_element}.{self.start_connector}"

    @property
    def end(self) -> str:
        return f"{self.end_element}.{self.end_connector}"


@dataclass(frozen=True)
class Experiment:
    """``ssd:DefaultExperiment``; ``step`` is the coupling step of the project's annotation, or the
    base step of an OSP fixed-step algorithm annotation (libcosim's)."""

    start: float | None = None
    stop: float | None = None
    step: float | None = None
    origin: Origin | None = field(default=None, compare=False)


@dataclass(frozen=True)
class SystemStructure:
    """A system of FMU components as an SSP package states it."""

    name: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...] = ()
    experiment: Experiment = Experiment()
    #: unit name -> SI exponents with factor and offset (``ssc:Unit/ssc:BaseUnit``)
    units: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    scene: SceneAnnotation | None = None
    description: str = ""
    source: str = ""  #: the package as given (for messages)

    def component(self, name: str) -> Component | None:
        return next((c for c in self.components if c.name == name), None)
