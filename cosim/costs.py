"""The effects that ran and what each cost: read from the fluid FMU, written to the results.

The fluid FMU reports its solver's per-component counters in the String output
``component_costs`` (JSON ``{"evaluations": {component: calls}, "seconds": {component: s}}``,
rolled-back work included).  The master reads it once, before the FMUs are terminated, and
:func:`record_effects` writes, next to the scene's effects and their parameters::

    /effects                      attrs: coupling (the mode), fluid_seconds (all components)
    /effects/fluid/<effect>       attrs: parameters (JSON), evaluations, seconds[, evaluated_in: the
                                  fused core kernel that computes it, e.g. pressure+artificial_viscosity]
    /effects/fluid_core/<part>    attrs: evaluations, seconds   (neighbour_search, density, pressure)
    /effects/structure/<effect>   attrs: parameters (JSON), fmu_parameters (JSON: what the FMU got);
                                  ambient_pressure (piston.ambient_pressure) also force_connection

A structure FMU reports no per-term time (one HHT step evaluates every term of eq. (28) at
once): its effects are recorded with the parameters they set.
"""

from __future__ import annotations

import json
from typing import Any, Mapping

from .errors import CosimError
from .fmi.fmi2 import Instance2
from .fmi.fmi3 import Instance3
from .results import ResultsWriter

COST_OUTPUT = "component_costs"


def read_fluid_costs(instance: Instance2 | Instance3 | None) -> dict[str, Any] | None:
    """The fluid FMU's counters, or None (an FMU without the output, or one that cannot answer)."""
    if instance is None or COST_OUTPUT not in instance.fmu.variables:
        return None
    try:
        costs = json.loads(instance.get_strings([COST_OUTPUT])[0])
    except (CosimError, ValueError):
        return None
    return costs if isinstance(costs, dict) and "seconds" in costs else None


def effects_report(scenario: Any, fluid_costs: Mapping[str, Any] | None) -> dict[str, Any]:
    # scenario: a cosim.scenario.Scenario (a layer above this module: typed by its use)
    """Plain data: the mode, each named effect with its parameters and (fluid) its cost."""
    evaluations = (fluid_costs or {}).get("evaluations", {})
    seconds = (fluid_costs or {}).get("seconds", {})
    fluid = {
        name: {
            "parameters": dict(params),
            "evaluations": int(evaluations.get(name, 0)),
            "seconds": float(seconds.get(name, 0.0)),
        }
        for name, params in scenario.fluid.effects.items()
    }
    core = {
        name: {"evaluations": int(evaluations.get(name, 0)), "seconds": float(seconds.get(name, 0.0))}
        for name in sorted(set(seconds) | set(evaluations))
        if name not in fluid
    }
    for name, entry in fluid.items():  # the solver may fuse an effect into a core kernel ("pressure+...")
        fused = [part for part in core if name in part.split("+")]
        if fused:
            entry["evaluated_in"] = fused[0]
    structure: dict[str, Any] = {}
    if scenario.uses_structure:
        for row in scenario.structure.parameter_roles:
            params = scenario.structure.effects.get(row.effect)
            entry = structure.setdefault(
                row.effect, {"parameters": None if params is None else dict(params), "fmu_parameters": {}}
            )
            if row.fmu_name is not None:
                entry["fmu_parameters"][row.fmu_name] = row.value
        structure = {name: entry for name, entry in structure.items() if entry["parameters"] is not None}
        # the piston's term of the structure side: the force connection's offset
        force = scenario.interface.force
        structure["ambient_pressure"] = {
            "parameters": {"pressure": scenario.interface.ambient_pressure},
            "fmu_parameters": {},
            "force_connection": {"factor": force.factor, "offset": force.offset},
        }
    return {
        "coupling": scenario.coupling.mode.name,
        "costs_reported": fluid_costs is not None,
        "fluid_seconds": float(sum(seconds.values())),
        "fluid": fluid,
        "fluid_core": core,
        "structure": structure,
    }


def effect_names(report: dict) -> list[str]:
    """``side.effect`` for every effect that ran."""
    return [f"fluid.{name}" for name in report["fluid"]] + [f"structure.{name}" for name in report["structure"]]


def record_effects(writer: ResultsWriter, report: Mapping[str, Any]) -> None:
    """``/effects/...`` in the results file (layout in the module docstring)."""
    assert writer.file is not None, "effects are recorded in the open results file"
    root = writer.file.require_group("effects")
    root.attrs["coupling"] = report["coupling"]
    root.attrs["fluid_seconds"] = report["fluid_seconds"]
    root.attrs["costs_reported"] = report["costs_reported"]
    for side in ("fluid", "fluid_core", "structure"):
        group = root.require_group(side)
        for name, entry in report[side].items():
            item = group.require_group(name)
            for key, value in entry.items():
                item.attrs[key] = json.dumps(value) if isinstance(value, dict) else value


def summary_lines(report: dict) -> list[str]:
    """The effects part of the run summary: one line per effect, with its time and share."""
    if not report:
        return []
    total = report["fluid_seconds"]
    lines = [f"  coupling       {report['coupling']}"]
    for k, (name, entry) in enumerate(report["fluid"].items()):
        cost = (
            f"{entry['seconds']:.3f} s ({_share(entry['seconds'], total)}), {entry['evaluations']} evaluations"
            if report["costs_reported"]
            else "cost not reported by the fluid FMU"
        )
        if "evaluated_in" in entry:
            cost = f"inside {entry['evaluated_in']} (fused kernel), {entry['evaluations']} evaluations"
        lines.append(f"  {'fluid effects' if k == 0 else '':<14} {name} {_params(entry['parameters'])}: {cost}")
    if not report["fluid"]:
        lines.append("  fluid effects  none (pressure terms only)")
    if report["fluid_core"]:
        core = ", ".join(
            f"{name} {entry['seconds']:.3f} s ({_share(entry['seconds'], total)})"
            for name, entry in report["fluid_core"].items()
            if entry["seconds"]
        )
        lines.append(f"  fluid core     {core}; all components {total:.3f} s")
    for k, (name, entry) in enumerate(report["structure"].items()):
        lines.append(f"  {'structure' if k == 0 else '':<14} {name} {_params(entry['parameters'])}")
    return lines


def _share(part: float, total: float) -> str:
    return f"{part / total:.0%}" if total > 0 else "-"


def _params(params: Mapping[str, Any]) -> str:
    return "{" + ", ".join(f"{k}: {v:g}" if isinstance(v, float) else f"{k}: {v}" for k, v in params.items()) + "}"
