"""Where the structure's energies come from for one run (:mod:`cosim.structure_energy`).

Made with the structure FMU's description at hand: a mapped energy output must be a Real output
(or local) of the FMU; the mass is the scenario's value of the mass parameter, else the FMU's
start value; the stiffnesses and the damping coefficient are the values the structure effects
give the FMU through ``structure.parameter_names``. A role the FMU's parameters are not mapped
to is unknown to the master (the FMU's own value applies), so a term needing it is missing, and
the summary says which key would provide it.
"""

from __future__ import annotations

from typing import Any, Mapping

from ..scenario import StructureSetup
from ..structure_energy import TERMS, StructureEnergy
from .unbuilt import PlanFMU

#: the structure-effect role each computed term needs, and the effect that sets it
_MODEL_ROLES = {"potential": ("stiffness", "spring"), "dissipated": ("damping", "damping")}
_FORMULAS = {
    "kinetic": "m v^2 / 2",
    "potential": "k (q - r)^2 / 2 + k3 (q - r)^4 / 4",
    "dissipated": "the sum of c v^2 h over the steps (trapezoidal rule)",
}


def mass_of(structure: StructureSetup, fmu: PlanFMU, parameters: Mapping[str, Any]) -> tuple[float | None, str]:
    """``(m, where it comes from)``: the mass parameter's value in ``parameters`` (what the FMU is
    given), else its start value in the FMU; ``(None, why)`` when neither is a positive number."""
    name = structure.mass_parameter
    if name is None:
        return None, "no mass parameter is mapped (structure.parameter_names.mass)"
    value: Any = parameters.get(name)
    where = f"parameter {name}"
    if value is None:
        var = fmu.variables.get(name)
        value, where = (var.start if var is not None else None), f"start value of {name}"
    try:
        mass = float(value)
    except (TypeError, ValueError):
        return None, f"the mass ({where}) is {value!r}, not a number"
    if not mass > 0.0:
        return None, f"the mass ({where}) is {mass!r}, not positive"
    return mass, where


def structure_energy(
    structure: StructureSetup, fmu: PlanFMU, parameters: Mapping[str, Any], problems: list[str]
) -> StructureEnergy:
    """The :class:`StructureEnergy` of ``structure`` (the scenario's :class:`StructureSetup`) with
    ``fmu``, whose parameters the plan sets to ``parameters``; a mapped energy output the FMU
    lacks is a problem (the run stops before it starts)."""
    outputs, sources, missing = {}, {}, []
    for term, name in structure.energies.items():
        var = fmu.variables.get(name)
        if var is None or var.type != "Real" or var.causality not in ("output", "local"):
            what = "no such variable" if var is None else f"a {var.causality} {var.type}"
            problems.append(
                f"structure.energies.{term}: FMU '{fmu.name}' has {what} {name!r}; allowed: a Real output "
                f"(or local) of the FMU; its outputs: {', '.join(fmu.names('output')) or 'none'}"
            )
            continue
        outputs[term] = name
        sources[term] = f"FMU output {name}"
    roles = {row.role: row for row in structure.parameter_roles}
    mass, mass_source = (None, "") if "kinetic" in outputs else mass_of(structure, fmu, parameters)
    values = {}
    for term, (role, effect) in _MODEL_ROLES.items():
        row = roles[role]
        if term in outputs:
            continue
        if row.fmu_name is None:
            missing.append(
                f"the {term} energy: the FMU reports none (structure.energies.{term}) and its {role} is "
                f"not mapped to a parameter (structure.parameter_names.{role}), so the master does not "
                f"know the FMU's own value"
            )
            continue
        values[role] = row.value
        symbol = {"stiffness": "k", "damping": "c"}[role]
        sources[term] = f"{_FORMULAS[term]}, {symbol} = {row.value:g} (structure.effects.{effect} -> {row.fmu_name})"
    cubic = roles["stiffness_cubic"]
    if "potential" not in outputs and "stiffness" in values:
        if cubic.fmu_name is not None:
            sources["potential"] += f", k3 = {cubic.value:g} (-> {cubic.fmu_name})"
        elif cubic.value != 0.0:
            del values["stiffness"], sources["potential"]
            missing.append(
                f"the potential energy: the FMU reports none (structure.energies.potential) and the "
                f"scene's spring is nonlinear (stiffness_cubic = {cubic.value:g}) while no FMU parameter is "
                "mapped to stiffness_cubic (structure.parameter_names.stiffness_cubic): the FMU's spring "
                "law is unknown"
            )
        else:
            sources["potential"] += ", k3 = 0 (structure.effects; no FMU parameter is mapped to stiffness_cubic)"
        if "potential" in sources:
            sources["potential"] += f", r = {structure.rest_position:g} (structure.rest_position)"
    if "kinetic" not in outputs:
        if mass is None:
            missing.append(f"the kinetic energy: the FMU reports none (structure.energies.kinetic) and {mass_source}")
        else:
            sources["kinetic"] = f"{_FORMULAS['kinetic']}, m = {mass:g} ({mass_source})"
    return StructureEnergy(
        outputs=outputs,
        mass=mass,
        stiffness=values.get("stiffness"),
        stiffness_cubic=cubic.value if cubic.fmu_name is not None else 0.0,
        damping=values.get("damping"),
        rest_position=structure.rest_position,
        sources={term: sources[term] for term in TERMS if term in sources},
        missing=tuple(missing),
    )
