"""An FMU on disk as the master sees it: version, declared capabilities, variables, log categories.

FMI 2.0 and FMI 3.0 co-simulation FMUs are read into one shape. Capabilities are keyed by the
master's names (the FMI 2.0 spellings, :data:`CAPABILITIES`); each maps to the attribute the
FMU's own version declares (``canGetAndSetFMUstate`` is ``canGetAndSetFMUState`` in FMI 3.0), and
:meth:`FMU.flag_name` gives that spelling for messages. The flags are read from the
``<CoSimulation>`` element as written, never probed by calling: FMUs from other tools may return
OK from a call their flags deny and fail later.

An FMU the master cannot run is refused here, before anything is loaded, with what is missing:
FMI 1.0, Model Exchange only (no ``<CoSimulation>``), or no binary for this platform.
"""

from __future__ import annotations

import difflib
import os
import shutil
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence
from xml.etree import ElementTree as ET

import fmpy
from fmpy.model_description import read_model_description

from ..errors import CosimError
from .fmi2 import Instance2
from .fmi3 import Instance3
from .logs import LogSettings

VERSIONS = ("2.0", "3.0")

#: master's capability name -> {FMI version: attribute of <CoSimulation>, or None: not in that version}
CAPABILITIES: dict[str, dict[str, str | None]] = {
    "canHandleVariableCommunicationStepSize": {
        "2.0": "canHandleVariableCommunicationStepSize",
        "3.0": "canHandleVariableCommunicationStepSize",
    },
    "canInterpolateInputs": {"2.0": "canInterpolateInputs", "3.0": None},
    "maxOutputDerivativeOrder": {"2.0": "maxOutputDerivativeOrder", "3.0": "maxOutputDerivativeOrder"},
    "canGetAndSetFMUstate": {"2.0": "canGetAndSetFMUstate", "3.0": "canGetAndSetFMUState"},
    "canSerializeFMUstate": {"2.0": "canSerializeFMUstate", "3.0": "canSerializeFMUState"},
    "providesDirectionalDerivative": {"2.0": "providesDirectionalDerivative", "3.0": "providesDirectionalDerivatives"},
    "canBeInstantiatedOnlyOncePerProcess": {
        "2.0": "canBeInstantiatedOnlyOncePerProcess",
        "3.0": "canBeInstantiatedOnlyOncePerProcess",
    },
    "needsExecutionTool": {"2.0": "needsExecutionTool", "3.0": "needsExecutionTool"},
    "providesIntermediateUpdate": {"2.0": None, "3.0": "providesIntermediateUpdate"},
    "mightReturnEarlyFromDoStep": {"2.0": None, "3.0": "mightReturnEarlyFromDoStep"},
    "canReturnEarlyAfterIntermediateUpdate": {"2.0": None, "3.0": "canReturnEarlyAfterIntermediateUpdate"},
    "hasEventMode": {"2.0": None, "3.0": "hasEventMode"},
}
_INTEGER_FLAGS = ("maxOutputDerivativeOrder",)

#: FMI 3.0 variable types read as the master's "Real" (the interface variables must be Real)
_REAL_TYPES = ("Real", "Float64")


@dataclass(frozen=True)
class Variable:
    """One model variable as declared in ``modelDescription.xml``.

    ``type`` is ``Real`` for FMI 2.0 Real and FMI 3.0 Float64 (the master's interface type);
    ``fmi_type`` is the FMU's own type name. ``derivative_of`` names the variable this one is the
    time derivative of; ``intermediate_update`` is FMI 3.0's attribute of that name.
    """

    name: str
    value_reference: int
    type: str
    causality: str
    variability: str
    unit: str
    start: Any  #: as fmpy reads it: the attribute's text (None: no start value)
    description: str
    fmi_type: str = ""
    minimum: object = None
    maximum: object = None
    derivative_of: str | None = None
    intermediate_update: bool = False


class FMU:
    """A co-simulation FMU on disk: its description, capabilities and variables (unzipped once)."""

    def __init__(self, path: str | os.PathLike[str], runnable: bool = True) -> None:
        """Read the FMU at ``path``; with ``runnable`` (the default) refuse one the master cannot
        run here; without, keep why in :attr:`problem` (``cosim inspect`` describes any FMU)."""
        self.path = Path(path)
        if not self.path.is_file():
            raise CosimError(f"FMU not found: {self.path}")
        try:
            self.model_description = read_model_description(str(self.path))
        except Exception as exc:  # noqa: BLE001 - any parse failure is one readable message
            raise CosimError(f"cannot read the model description of {self.path}: {exc}") from exc
        md = self.model_description
        self.fmi_version = md.fmiVersion
        if md.fmiVersion not in VERSIONS:
            raise CosimError(
                f"{self.path.name}: an FMI {md.fmiVersion} FMU; allowed: FMI 2.0 or FMI 3.0 co-simulation FMUs"
            )
        interface = md.coSimulation or md.modelExchange
        self.model_identifier = interface.modelIdentifier if interface is not None else ""
        self.declared, intermediate = _declared(self.path)
        self.capabilities: dict[str, bool | int] = {name: self._flag(name) for name in CAPABILITIES}
        self.variables = {v.name: _variable(v, v.name in intermediate) for v in md.modelVariables}
        self.log_categories = [c.name for c in (md.logCategories or [])]
        #: unit name -> its SI exponents, factor and offset (``UnitDefinitions/Unit/BaseUnit``)
        self.unit_definitions = {u.name: _base_unit(u.baseUnit) for u in (md.unitDefinitions or [])}
        self._unzip_dir: str | None = None
        #: why the master cannot run this FMU here (None: it can)
        self.problem = self._not_co_simulation() or self._missing_binary()
        if runnable and self.problem:
            raise CosimError(self.problem)

    # -- what the FMU declares --------------------------------------------------------------------

    def _flag(self, name: str) -> bool | int:
        attribute = CAPABILITIES[name][self.fmi_version]
        raw = self.declared.get(attribute) if attribute else None
        if name in _INTEGER_FLAGS:
            return int(raw) if raw not in (None, "") else 0
        return raw in ("true", "1")

    def flag_name(self, name: str) -> str:
        """How this FMU's FMI version spells the master's capability ``name``."""
        return CAPABILITIES.get(name, {}).get(self.fmi_version) or name

    @property
    def name(self) -> str:
        return self.model_description.modelName

    @property
    def guid(self) -> str:
        """FMI 2.0 ``guid``, FMI 3.0 ``instantiationToken``: the identity of the model's build."""
        return self.model_description.guid or ""

    @property
    def default_tolerance(self) -> float | None:
        """``DefaultExperiment/@tolerance``, the relative tolerance FMPy passes when given none."""
        experiment = self.model_description.defaultExperiment
        tolerance = getattr(experiment, "tolerance", None) if experiment is not None else None
        return float(tolerance) if tolerance not in (None, "") else None

    @property
    def binary_dir(self) -> str:
        """The ``binaries/`` folder fmpy loads on this machine for this FMU's FMI version."""
        return fmpy.platform if self.fmi_version == "2.0" else fmpy.platform_tuple

    def platforms(self) -> list[str]:
        """The ``binaries/<platform>`` folders the archive holds (``sources`` too when it carries C code)."""
        with zipfile.ZipFile(self.path) as archive:
            names = archive.namelist()
        found = sorted(
            {n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[2]}
        )
        if any(n.startswith("sources/") and n.endswith(".c") for n in names):
            found.append("sources")
        return found

    def interfaces(self) -> list[str]:
        """The interface types the FMU declares: ``co-simulation``, ``model exchange``."""
        md = self.model_description
        return [
            name
            for name, element in (("co-simulation", md.coSimulation), ("model exchange", md.modelExchange))
            if element is not None
        ]

    def _not_co_simulation(self) -> str | None:
        if self.model_description.coSimulation is not None:
            return None
        offered = "Model Exchange only" if self.model_description.modelExchange is not None else "no interface type"
        return (
            f"{self.path.name}: {offered}: it declares no <CoSimulation> element, so it has no doStep and no "
            "solver of its own. The master steps co-simulation FMUs; allowed: an FMI 2.0 or 3.0 co-simulation "
            "FMU (export it as co-simulation)"
        )

    def _missing_binary(self) -> str | None:
        library = f"binaries/{self.binary_dir}/{self.model_identifier}{fmpy.sharedLibraryExtension}"
        with zipfile.ZipFile(self.path) as archive:
            if library in archive.namelist():
                return None
        present = [p for p in self.platforms() if p != "sources"]
        have = f"binaries for {', '.join(present)} only" if present else "no binaries"
        return (
            f"{self.path.name}: {have}; this machine needs {library} (FMI {self.fmi_version}, "
            f"{fmpy.platform_tuple}). Allowed: an FMU with a binary for this platform; ask its exporter for one"
        )

    def interpolation_support(self, input_name: str) -> str | None:
        """Why the master cannot give ``input_name`` a time derivative over a step (None: it can).

        FMI 2.0: ``canInterpolateInputs`` (fmi2SetRealInputDerivatives). FMI 3.0 has no input
        derivatives; the master sets the input inside the step through intermediate update:
        ``providesIntermediateUpdate`` and ``intermediateUpdate="true"`` on the input.
        """
        if self.fmi_version == "2.0":
            return None if self.capabilities["canInterpolateInputs"] else 'canInterpolateInputs="false"'
        missing = []
        if not self.capabilities["providesIntermediateUpdate"]:
            missing.append('providesIntermediateUpdate="false"')
        if not self.variables[input_name].intermediate_update:
            missing.append(f'no intermediateUpdate="true" on {input_name}')
        return ", ".join(missing) or None

    def names(self, causality: str | None = None) -> list[str]:
        return [n for n, v in self.variables.items() if causality is None or v.causality == causality]

    def variable(self, name: str) -> Variable:
        try:
            return self.variables[name]
        except KeyError:
            near = difflib.get_close_matches(name, list(self.variables), n=3)
            hint = f"; did you mean {', '.join(map(repr, near))}?" if near else ""
            raise CosimError(
                f"FMU '{self.name}' ({self.path.name}) has no variable {name!r}{hint} "
                f"variables: {', '.join(self.variables)}"
            ) from None

    # -- instances ------------------------------------------------------------------------------

    def instantiate(
        self, instance_name: str, log: LogSettings | None = None, interpolated_inputs: Sequence[str] = ()
    ) -> Instance2 | Instance3:
        """A new instance; ``log`` is a :class:`~cosim.fmi.logs.LogSettings` (default: logging off);
        ``interpolated_inputs`` the inputs the master will ramp over each step (FMI 3.0 instances
        ask for them as intermediate variables)."""
        if self._unzip_dir is None:
            self._unzip_dir = fmpy.extract(str(self.path))
        settings = log if log is not None else LogSettings()
        if self.fmi_version == "2.0":
            return Instance2(self, instance_name, self._unzip_dir, settings)
        return Instance3(self, instance_name, self._unzip_dir, settings, interpolated_inputs)

    def close(self) -> None:
        """Remove the unzipped copy (call after every instance is freed)."""
        if self._unzip_dir is not None:
            shutil.rmtree(self._unzip_dir, ignore_errors=True)
            self._unzip_dir = None


def _declared(path: Path) -> tuple[dict[str, str], set[str | None]]:
    """The ``<CoSimulation>`` attributes exactly as written (strings), and the names of the
    variables declaring ``intermediateUpdate="true"`` (FMI 3.0; fmpy does not read it)."""
    with zipfile.ZipFile(path) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    element = root.find("CoSimulation")
    variables = root.find("ModelVariables")
    intermediate = {
        v.get("name")
        for v in (variables if variables is not None else [])
        if v.get("intermediateUpdate") in ("true", "1")
    }
    return (dict(element.attrib) if element is not None else {}), intermediate


#: the attributes of FMI's BaseUnit: SI exponents, then factor and offset to the base unit
BASE_UNIT_EXPONENTS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _base_unit(base: Any) -> dict[str, float]:
    """A ``BaseUnit`` as ``{exponent name: int, "factor": float, "offset": float}`` ({} when absent)."""
    if base is None:
        return {}
    out: dict[str, float] = {name: int(getattr(base, name, 0) or 0) for name in BASE_UNIT_EXPONENTS}
    out.update(factor=float(getattr(base, "factor", 1.0)), offset=float(getattr(base, "offset", 0.0)))
    return out


def _unit_of(variable: Any) -> str:
    if getattr(variable, "unit", None):
        return variable.unit
    declared = getattr(variable, "declaredType", None)
    return getattr(declared, "unit", None) or ""


def _variable(v: Any, intermediate_update: bool) -> Variable:
    derivative = getattr(v, "derivative", None)
    return Variable(
        name=v.name,
        value_reference=v.valueReference,
        type="Real" if v.type in _REAL_TYPES else v.type,
        causality=v.causality,
        variability=v.variability,
        unit=_unit_of(v),
        start=v.start,
        description=v.description or "",
        fmi_type=v.type,
        minimum=getattr(v, "min", None),
        maximum=getattr(v, "max", None),
        derivative_of=derivative.name if derivative is not None else None,
        intermediate_update=intermediate_update,
    )
