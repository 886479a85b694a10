"""Parameter values against what an FMU declares: their type and their ``min``/``max``.

Checked when the plan is built, before any FMU is instantiated, so a value the FMU would refuse
at initialisation (a mass of 0, ``alpha: 0.5``) stops the run before its results file is touched.
The bounds are the model description's ``min``/``max`` (inclusive, as FMI defines them); a project
FMU's interface table (:mod:`fmus.specs`) also says which lower bounds are exclusive (``mass > 0``),
which the model description cannot express.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

from fmus.specs import SPECS

from .unbuilt import PlanFMU

#: the integer types of FMI 2.0 (Integer is 32-bit) and FMI 3.0, with their ranges
_INTEGER_RANGES = {
    "Integer": 32,
    "Enumeration": 32,
    "Int8": 8,
    "Int16": 16,
    "Int32": 32,
    "Int64": 64,
    "UInt8": -8,
    "UInt16": -16,
    "UInt32": -32,
    "UInt64": -64,
}
_REAL_TYPES = ("Real", "Float64", "Float32")


def _integer_range(fmi_type: str) -> tuple[int, int]:
    bits = _INTEGER_RANGES[fmi_type]
    return (0, 2**-bits - 1) if bits < 0 else (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1)


def _number(text: Any) -> float | None:
    try:
        return None if text is None else float(text)
    except (TypeError, ValueError):
        return None


def value_problem(fmu: PlanFMU, name: str, value: Any) -> str | None:
    """Why ``value`` is not allowed for the FMU's parameter ``name`` (None when it is)."""
    var = fmu.variables[name]
    fmi_type = getattr(var, "fmi_type", "") or var.type
    is_number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if fmi_type in _REAL_TYPES:
        if not is_number:
            return f"{value!r} is {type(value).__name__}; allowed: a number ({fmi_type} parameter)"
        number = float(value)
    elif fmi_type in _INTEGER_RANGES:
        if not is_number or (isinstance(value, float) and not value.is_integer()):
            return f"{value!r} is not an integer; allowed: an integer ({fmi_type} parameter)"
        lowest, highest = _integer_range(fmi_type)
        if not lowest <= value <= highest:
            return f"{value!r} is out of the {fmi_type} range; allowed: {lowest} .. {highest}"
        number = float(value)
    elif fmi_type == "Boolean":
        return (
            None
            if isinstance(value, bool)
            else f"{value!r} is {type(value).__name__}; allowed: true or false (Boolean parameter)"
        )
    elif fmi_type == "String":
        return (
            None
            if isinstance(value, str)
            else f"{value!r} is {type(value).__name__}; allowed: a string (String parameter)"
        )
    else:
        return None
    low, high = _number(var.minimum), _number(var.maximum)
    spec = SPECS.get(fmu.name)
    declared = next((v for v in spec.variables if v.name == name), None) if spec is not None else None
    exclusive = bool(declared is not None and declared.exclusive_minimum)
    choices = getattr(declared, "choices", None)
    if choices is not None and value not in choices:
        return f"{value!r} is not allowed; allowed: one of {', '.join(map(repr, choices))}"
    too_low = low is not None and (number <= low if exclusive else number < low)
    too_high = high is not None and number > high
    if too_low or too_high or not math.isfinite(number):
        bounds = [
            f"{'>' if exclusive else '>='} {low:g}" if low is not None else "",
            f"<= {high:g}" if high is not None else "",
        ]
        return (
            f"{value!r} is outside what FMU '{fmu.name}' declares for {name}; allowed: "
            f"{' and '.join(b for b in bounds if b) or 'a finite number'}"
        )
    return None


def check_parameter_values(
    fmu: PlanFMU,
    label: str,
    parameters: Mapping[str, Any],
    problems: list[str],
    where: Callable[[str], str] | None = None,
) -> None:
    """One problem per parameter value the FMU's declaration refuses (unknown names are reported
    elsewhere); ``where(name)`` gives the scenario key that set it (default ``<label>.parameters.<name>``)."""
    for name, value in parameters.items():
        if name not in fmu.variables:
            continue
        problem = value_problem(fmu, name, value)
        if problem:
            key = where(name) if where is not None else f"{label}.parameters.{name}"
            problems.append(f"{key}: {problem}")
