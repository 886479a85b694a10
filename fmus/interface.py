"""Declarative FMU interfaces: the single source of truth for variables, units and capabilities.

An :class:`FmuSpec` lists every variable of one FMU (name, causality, variability, type, unit,
start value, allowed range, initial dependencies) and its FMI 2.0 co-simulation capability
flags.  The same object is used

- by the pythonfmu adapters, to register their variables (``register_interface``) and to check
  parameter values (:func:`check_value`), and
- by the build (:mod:`fmus.model_description`), to write units, declared types, ``min``/``max``,
  ``ModelStructure`` and the ``CoSimulation`` flags into ``modelDescription.xml``,

so that what an FMU does and what its model description claims cannot drift apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

#: SI base-unit exponents of every unit an FMU may declare (FMI 2.0 ``BaseUnit`` attributes).
UNITS: Mapping[str, Mapping[str, int]] = {
    "1": {},
    "s": {"s": 1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "kg": {"kg": 1},
    "kg/s": {"kg": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N/m3": {"kg": 1, "m": -2, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "kg/m2": {"kg": 1, "m": -2},
    "kg/m3": {"kg": 1, "m": -3},
    "J/m2": {"kg": 1, "s": -2},
    "J/kg": {"m": 2, "s": -2},
    "kg/(m.s)": {"kg": 1, "m": -1, "s": -1},
}

#: Declared type (``TypeDefinitions/SimpleType``) used for each unit: name and physical quantity.
QUANTITIES: Mapping[str, str] = {
    "1": "Dimensionless",
    "s": "Time",
    "m": "Length",
    "m/s": "Velocity",
    "m/s2": "Acceleration",
    "kg": "Mass",
    "kg/s": "DampingCoefficient",
    "N": "Force",
    "N/m": "Stiffness",
    "N/m3": "CubicStiffness",
    "J": "Energy",
    "Pa": "Pressure",
    "kg/m2": "MassPerArea",
    "kg/m3": "Density",
    "J/m2": "EnergyPerArea",
    "J/kg": "SpecificEnergy",
    "kg/(m.s)": "MomentumPerArea",
}

CAUSALITIES = ("parameter", "input", "output", "local")
VARIABILITIES = ("constant", "fixed", "tunable", "discrete", "continuous")
TYPES = ("Real", "Integer", "Boolean", "String")

#: Every co-simulation flag an FMU spec must decide explicitly (FMI 2.0 §4.3.1).
CAPABILITY_FLAGS = (
    "needsExecutionTool",
    "canHandleVariableCommunicationStepSize",
    "canInterpolateInputs",
    "maxOutputDerivativeOrder",
    "canRunAsynchronuously",
    "canBeInstantiatedOnlyOncePerProcess",
    "canNotUseMemoryManagementFunctions",
    "canGetAndSetFMUstate",
    "canSerializeFMUstate",
    "providesDirectionalDerivative",
)


@dataclass(frozen=True)
class Variable:
    """One scalar variable of an FMU.

    Parameters
    ----------
    name, causality, variability, type
        As in FMI 2.0 ``ScalarVariable``.
    start
        Start value (required for inputs and parameters).
    unit
        Unit of a Real variable, a key of :data:`UNITS`, or ``None`` for no unit.
    description
        One line for the model description.
    minimum, maximum
        Inclusive bounds written as ``min``/``max`` and enforced by :func:`check_value`.
    exclusive_minimum
        When true, ``minimum`` itself is not allowed (for example ``mass > 0``).
    choices
        Allowed values of a String parameter.
    initial_dependencies
        For outputs: the inputs and parameters the value at the end of initialisation depends
        on (``ModelStructure/InitialUnknowns``).  Outputs at later communication points depend
        on no input directly (co-simulation outputs are computed by ``doStep``), so the
        ``Outputs`` entries carry ``dependencies=""``.
    """

    name: str
    causality: str
    variability: str
    type: str = "Real"
    start: Any = None
    unit: str | None = None
    description: str = ""
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    choices: tuple[str, ...] | None = None
    initial_dependencies: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.causality not in CAUSALITIES:
            raise ValueError(f"Variable {self.name!r}: causality={self.causality!r}, allowed {CAUSALITIES}")
        if self.variability not in VARIABILITIES:
            raise ValueError(f"Variable {self.name!r}: variability={self.variability!r}, allowed {VARIABILITIES}")
        if self.type not in TYPES:
            raise ValueError(f"Variable {self.name!r}: type={self.type!r}, allowed {TYPES}")
        if self.unit is not None and self.unit not in UNITS:
            raise ValueError(f"Variable {self.name!r}: unit={self.unit!r}, allowed {sorted(UNITS)}")
        if self.unit is not None and self.type != "Real":
            raise ValueError(f"Variable {self.name!r}: only Real variables carry a unit, not {self.type}")
        if self.causality in ("parameter", "input") and self.start is None:
            raise ValueError(f"Variable {self.name!r}: a {self.causality} needs a start value")
        if self.initial_dependencies and self.causality != "output":
            raise ValueError(f"Variable {self.name!r}: only outputs have initial_dependencies")

    @property
    def initial(self) -> str | None:
        """FMI ``initial`` attribute: outputs are computed (``calculated``), the rest default."""
        return "calculated" if self.causality == "output" else None

    def allowed(self) -> str:
        """Human-readable statement of the values this variable accepts."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        parts = []
        if self.minimum is not None:
            parts.append(f"{self.name} {'>' if self.exclusive_minimum else '>='} {self.minimum:g}")
        if self.maximum is not None:
            parts.append(f"{self.name} <= {self.maximum:g}")
        if self.type in ("Real",):
            parts.append("finite")
        return " and ".join(parts) if parts else "any value"


@dataclass(frozen=True)
class FmuSpec:
    """Interface and capabilities of one FMU.

    Parameters
    ----------
    name
        Model identifier: the FMU file is ``<name>.fmu`` and its binary ``<name>.so``.
    description
        Model description text.
    variables
        In value-reference order (the value reference of ``variables[i]`` is ``i``).
    capabilities
        Every flag of :data:`CAPABILITY_FLAGS`; the build writes exactly these (under FMI 3.0's
        spellings for an FMI 3.0 build).
    fmi_version
        ``"2.0"`` or ``"3.0"``: the standard the FMU is built against.
    """

    name: str
    description: str
    variables: tuple[Variable, ...]
    capabilities: Mapping[str, Any] = field(default_factory=dict)
    fmi_version: str = "2.0"

    def __post_init__(self) -> None:
        names = [v.name for v in self.variables]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"FmuSpec {self.name!r}: duplicate variable names {duplicates}")
        missing = [f for f in CAPABILITY_FLAGS if f not in self.capabilities]
        unknown = [f for f in self.capabilities if f not in CAPABILITY_FLAGS]
        if missing or unknown:
            raise ValueError(f"FmuSpec {self.name!r}: capability flags missing {missing}, unknown {unknown}")
        for v in self.variables:
            for dep in v.initial_dependencies:
                if dep not in names:
                    raise ValueError(f"FmuSpec {self.name!r}: {v.name!r} depends on unknown variable {dep!r}")

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(f"FMU {self.name!r} has no variable {name!r}; it has {[v.name for v in self.variables]}")

    def value_reference(self, name: str) -> int:
        return [v.name for v in self.variables].index(self.variable(name).name)

    def of_causality(self, causality: str) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if v.causality == causality)


def check_value(var: Variable, value: Any) -> str | None:
    """Return ``None`` when ``value`` is allowed for ``var``, otherwise a message naming the
    variable, the value and what is allowed."""
    bad = False
    if var.choices is not None:
        bad = value not in var.choices
    elif var.type in ("Real", "Integer"):
        try:
            number = float(value)
        except (TypeError, ValueError):
            bad = True
        else:
            bad = not math.isfinite(number)
            if not bad and var.minimum is not None:
                bad = number <= var.minimum if var.exclusive_minimum else number < var.minimum
            if not bad and var.maximum is not None:
                bad = number > var.maximum
    if bad:
        return f"{var.causality} {var.name} = {value!r} is not allowed: allowed values are {var.allowed()}"
    return None
