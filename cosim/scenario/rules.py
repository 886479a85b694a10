"""The rules across a scenario's sections, checked after the schema and before anything is built.

They need no FMU: the coupling mode against the tube's ends, the structure's variables, effects
and parameters, the connections against the piston, the times against the coupling step, the
strategy against the mode, and the fluid package's own verdict on the configuration. Each rule
adds one line per problem (key path, value, what is allowed) and fills the defaults that depend
on other keys (``coupling.mode``, the connections, the structure's variables, the builtin FMU's
input hold, the guard's largest displacement). :func:`check_scenario` runs them all.
"""

from __future__ import annotations

import difflib
import math
from typing import Any

from ..scene import COUPLING_MODES, STRUCTURE_EFFECTS
from ..spec import Problems
from ..strategies import COUPLED
from . import fluid_options, gas_rules, planar_options
from .auto_strategy import AUTO
from .schema import (
    AXIS_SIGN,
    BUILTIN_STRUCTURE,
    BUILTIN_STRUCTURE_ENERGIES,
    BUILTIN_STRUCTURE_VARIABLES,
    CONNECTION_TARGETS,
    STRUCTURE_ROLES,
    is_fmu_path,
    piston_end,
    project_structure_fmus,
)
from .setup import whole_steps

#: the builtin structure FMU's parameter choosing how it uses its force input over a step
_BUILTIN_HOLD = {"linear": "linear", "constant": "hold"}
#: relative tolerance of the agreement between the connections and the piston
_AGREE = 1e-12
#: the most coupling steps a run may take: at the master's ~13 us per step alone, a run of more
#: than a billion steps takes days, and its interface history tens of gigabytes
MAX_COUPLING_STEPS = 10**9
#: a coupling step is at least this many times the spacing of the floating-point times of the run
#: (t_n = t0 + n H must be exact to ~1e-6 of H, or FMUs see steps that do not meet)
_TIME_RESOLUTION = 1e-6


def check_scenario(scenario: dict[str, Any], problems: Problems) -> None:
    """Every rule, in order; fills the derived defaults in ``scenario`` (a resolved mapping)."""
    fluid = scenario.get("fluid")
    if fluid is None:
        return
    end = piston_end(scenario)
    mode = resolve_mode(scenario, end, problems)
    if end is None:
        for key in ("structure", "piston", "connections"):
            if key in scenario:
                problems.add(
                    key,
                    f"given but neither fluid.left nor fluid.right is 'piston'; "
                    f"allowed: no {key} section for a rigid tube",
                )
    elif mode != "none":  # with mode none the piston's sections may stay, unused
        for key in ("structure", "piston"):
            if key not in scenario:
                problems.add(
                    key, f"missing; fluid.{end} is 'piston', so a {key} section is needed (or make fluid.{end} 'fixed')"
                )
    structure = scenario.get("structure")
    if structure is not None:
        check_structure(structure, problems)
    if end is not None and "piston" in scenario and "connections" not in scenario:
        scenario["connections"] = default_connections(end, scenario["piston"], structure)
    if "connections" in scenario:
        check_connections(scenario["connections"], problems)
        if not problems and end is not None and "piston" in scenario:
            check_interface(scenario["connections"], end, scenario["piston"], problems)
            if structure is not None and not problems:
                check_axis(structure, scenario["connections"], problems)
    check_times(scenario, problems)
    check_strategy(scenario, end, problems)
    if not problems:
        gas_rules.check_substeps(scenario, problems)
    if not problems and fluid["dimension"] == 2:
        verdict = planar_options.check_planar_config(planar_options.planar_config_mapping(fluid))
        if verdict:
            problems.add("fluid", f"rejected by fluid.planar.PlanarConfig: {verdict}")
    elif not problems:
        verdict = fluid_options.check_fluid_config(fluid_options.fluid_config_mapping(fluid))
        if verdict:
            problems.add("fluid", f"rejected by fluid.FluidConfig: {verdict}")


def resolve_mode(scenario: dict[str, Any], end: str | None, problems: Problems) -> str:
    """``coupling.mode``, defaulted from the tube's ends; a coupled mode needs a piston."""
    coupling = scenario["coupling"]
    mode = coupling.get("mode")
    if mode is None:
        mode = coupling["mode"] = "two_way" if end else "none"
    elif end is None and COUPLING_MODES[mode].needs_structure:
        problems.add(
            "coupling.mode",
            f"{mode!r} couples a structure but no tube end is a piston; allowed: 'none' (or make an end 'piston')",
        )
    return mode


def check_strategy(scenario: dict[str, Any], end: str | None, problems: Problems) -> None:
    """A coupling strategy needs a piston; a piston needs a coupling strategy."""
    strategy = scenario["coupling"]["strategy"]
    coupled = COUPLED + (AUTO,)
    if end is None and strategy in coupled:
        problems.add(
            "coupling.strategy",
            f"{strategy!r} couples a structure but no tube end is a piston; "
            "allowed: 'fluid_only' (or make an end 'piston')",
        )
    if end is not None and strategy not in coupled:
        problems.add("coupling.strategy", f"{strategy!r} ignores the piston; allowed: {', '.join(coupled)}")
    mode = scenario["coupling"].get("mode")
    if scenario["coupling"].get("step_control") and (end is None or mode not in (None, "two_way")):
        problems.add(
            "coupling.step_control",
            f"adapts the step to the coupling error of a moving piston, but "
            f"{'no tube end is a piston' if end is None else f'coupling.mode is {mode!r}'}"
            "; allowed: no coupling.step_control (a fixed step), or a piston with coupling.mode two_way",
        )


def check_structure(structure: dict[str, Any], problems: Problems) -> None:
    """The FMU's name, its variables (defaults for the builtin FMU), input hold and effects."""
    check_fmu_name(structure, problems)
    builtin = structure["fmu"] == BUILTIN_STRUCTURE
    defaults = BUILTIN_STRUCTURE_VARIABLES if builtin else {}
    variables = {role: structure["variables"].get(role, defaults.get(role)) for role in STRUCTURE_ROLES}
    for role in ("force", "displacement", "velocity"):
        if variables[role] is None:
            problems.add(
                f"structure.variables.{role}",
                f"missing; a foreign FMU needs the name of its variable for the role '{role}'",
            )
    structure["variables"] = variables
    check_distinct_variables(variables, problems)
    if builtin:
        structure["energies"] = {**BUILTIN_STRUCTURE_ENERGIES, **structure["energies"]}
    check_input_hold(structure, builtin, problems)
    check_structure_effects(structure, builtin, problems)


def check_distinct_variables(variables: dict[str, Any], problems: Problems) -> None:
    """One FMU variable per role: a variable read as both displacement and velocity is neither.
    Each role sharing a variable is named (which of them is the mistake only the user knows)."""
    roles_of: dict[str, list[str]] = {}
    for role, name in variables.items():
        if name is not None:
            roles_of.setdefault(name, []).append(role)
    for name, roles in roles_of.items():
        for role in roles if len(roles) > 1 else ():
            others = " and ".join(f"structure.variables.{r}" for r in roles if r != role)
            problems.add(
                f"structure.variables.{role}",
                f"{name!r} is also the variable of {others}; allowed: a different variable for each role",
            )


def check_fmu_name(structure: dict[str, Any], problems: Problems) -> None:
    value = structure["fmu"]
    if value == BUILTIN_STRUCTURE or is_fmu_path(value) or value in project_structure_fmus():
        return
    names = (BUILTIN_STRUCTURE,) + project_structure_fmus()
    near = difflib.get_close_matches(value, names, n=1)
    hint = f"did you mean {near[0]!r}? " if near else ""
    problems.add(
        "structure.fmu",
        f"{value!r} is neither a project FMU nor an FMU file; {hint}allowed: "
        f"{', '.join(map(repr, names))} or the path of a .fmu file",
    )


def check_input_hold(structure: dict[str, Any], builtin: bool, problems: Problems) -> None:
    """``input_hold`` and, for the builtin FMU, its ``force_interpolation`` parameter agree."""
    params = structure["parameters"]
    if not builtin:  # the default depends on the flags the FMU declares: resolved by cosim.plan
        return
    given = params.get("force_interpolation")
    if given is not None:
        by_param = {v: k for k, v in _BUILTIN_HOLD.items()}.get(given)
        if by_param is None:
            problems.add(
                "structure.parameters.force_interpolation",
                f"{given!r} is not allowed; allowed: {', '.join(map(repr, _BUILTIN_HOLD.values()))}",
            )
            return
        if structure.get("input_hold", by_param) != by_param:
            problems.add(
                "structure.input_hold",
                f"{structure['input_hold']!r} contradicts parameters.force_interpolation = {given!r}",
            )
            return
        structure["input_hold"] = by_param
    structure.setdefault("input_hold", "linear")
    params["force_interpolation"] = _BUILTIN_HOLD[structure["input_hold"]]


def check_structure_effects(structure: dict[str, Any], builtin: bool, problems: Problems) -> None:
    """Structure effects against the parameters (and parameter names against the FMU kind): a value
    named in two places must agree (for the builtin FMU, and for a foreign FMU the roles
    ``structure.parameter_names`` maps to its parameters)."""
    effects, names, params = structure["effects"], structure["parameter_names"], structure["parameters"]
    if builtin and names:
        problems.add(
            "structure.parameter_names",
            f"{names!r} given for the builtin FMU, whose parameter names are "
            "fixed; allowed: only with a foreign structure.fmu",
        )
    for effect, cls in STRUCTURE_EFFECTS.items():
        for role, value in cls.fmu_parameters(effects.get(effect)).items():
            if not builtin and role not in names:
                continue  # a foreign FMU's own parameters stand unless a role is mapped to one of them
            fmu_name = names.get(role, role)
            if fmu_name in params and params[fmu_name] != value:
                source = (
                    f"structure.effects.{effect}" if effect in effects else f"{effect} not named in structure.effects"
                )
                problems.add(
                    f"structure.parameters.{fmu_name}",
                    f"{params[fmu_name]!r} contradicts {source} ({role} = {value!r}); name it once, in "
                    f"structure.effects.{effect}",
                )


def end_sign(end: str) -> float:
    """-1 at the left end (the gas, on the piston's +x side, pushes it towards -x), +1 at the right."""
    return -1.0 if end == "left" else 1.0


def default_connections(
    end: str, piston: dict[str, Any], structure: dict[str, Any] | None = None
) -> list[dict[str, Any]]:
    """The connections of a piston at ``end`` whose structure measures its displacement in m, along
    its ``orientation`` (``a = +1`` along x, ``-1`` against), from its ``rest_position`` ``r``: the
    wall moves by ``a (q - r)`` at the velocity ``a v`` and the structure gets the force ``s a A (p -
    p_ambient)`` along its own axis (:func:`check_interface`)."""
    structure = structure or {}
    a = AXIS_SIGN[structure.get("orientation", "along_x")]
    rest = structure.get("rest_position", 0.0)
    area, p_amb = piston["area"], piston["ambient_pressure"]
    factor = end_sign(end) * a * area
    offset = -a * rest + 0.0  # + 0.0: no -0.0 in the record
    return [
        {"from": "fluid.wall_pressure", "to": "structure.force", "factor": factor, "offset": -factor * p_amb},
        {"from": "structure.displacement", "to": "fluid.wall_displacement", "factor": a, "offset": offset},
        {"from": "structure.velocity", "to": "fluid.wall_velocity", "factor": a, "offset": 0.0},
    ]


def check_axis(structure: dict[str, Any], connections: list[dict[str, Any]], problems: Problems) -> None:
    """``structure.orientation`` and ``rest_position`` against the fluid.wall_displacement connection
    (the sign of its factor is the axis); fills both when not given.

    The rest position defaults to where that connection puts the gas's wall at its tube end
    (``-offset / factor``); given, it may differ from that (a structure starting displaced from
    its spring's rest: the connection's offset then says where the wall starts). The builtin FMU's
    spring is relaxed at 0."""
    wall = next(c for c in connections if c["to"] == "fluid.wall_displacement")
    a = wall["factor"]
    implied = "along_x" if a > 0 else "against_x"
    given = structure.setdefault("orientation", implied)
    if given != implied:
        problems.add(
            "structure.orientation",
            f"{given!r} contradicts the fluid.wall_displacement connection's factor "
            f"{a!r} ({implied}); allowed: {implied!r}, or connections with the "
            "factor's sign flipped (state the axis once: leave one out)",
        )
    builtin = structure["fmu"] == BUILTIN_STRUCTURE
    rest = structure.setdefault("rest_position", 0.0 if builtin else -wall["offset"] / a + 0.0)
    if builtin and rest != 0.0:
        problems.add(
            "structure.rest_position",
            f"{rest!r}; allowed: 0.0 (the builtin FMU's spring is relaxed at "
            "displacement 0; to start it displaced, see structure.parameters.x0)",
        )


def check_connections(connections: list[dict[str, Any]], problems: Problems) -> None:
    """Each input fed once, from a source that can feed it."""
    seen: dict[str, int] = {}
    for i, conn in enumerate(connections):
        allowed = CONNECTION_TARGETS[conn["to"]]
        if conn["from"] not in allowed:
            problems.add(
                f"connections[{i}].from", f"{conn['from']!r} cannot feed {conn['to']!r}; allowed: {', '.join(allowed)}"
            )
        if conn["to"] in seen:
            problems.add(
                f"connections[{i}].to",
                f"{conn['to']!r} is already fed by connections[{seen[conn['to']]}]; allowed: one connection per input",
            )
        seen.setdefault(conn["to"], i)
    for target in CONNECTION_TARGETS:
        if target not in seen:
            problems.add(
                "connections",
                f"nothing feeds {target!r}; allowed: a list connecting all of {', '.join(CONNECTION_TARGETS)}",
            )


def check_interface(connections: list[dict[str, Any]], end: str, piston: dict[str, Any], problems: Problems) -> None:
    """The connections state the piston's area and ambient pressure a second time: they must agree.

    With ``a`` the wall-displacement factor (the structure's axis and length unit against the
    tube's: -1 for an FMU whose axis points the other way), the wall velocity is ``a`` times the
    structure's velocity and the force on the structure along its own axis is
    ``s a A (p - p_ambient)`` (``s`` from :func:`end_sign`): the work the gas does on the wall is
    the work the structure receives.
    """
    index = {conn["to"]: i for i, conn in enumerate(connections)}
    wall, velocity, force = (
        connections[index[t]] for t in ("fluid.wall_displacement", "fluid.wall_velocity", "structure.force")
    )
    a = wall["factor"]
    if a == 0.0:
        problems.add(
            f"connections[{index['fluid.wall_displacement']}].factor",
            "0.0 leaves the gas's wall fixed; allowed: a non-zero factor (coupling.mode: one_way holds the "
            "wall without it)",
        )
        return
    where_v = f"connections[{index['fluid.wall_velocity']}]"
    if not _agree(velocity["factor"], a):
        problems.add(
            f"{where_v}.factor",
            f"{velocity['factor']!r} contradicts the fluid.wall_displacement factor "
            f"{a!r}; allowed: {a!r} (the wall's velocity is the rate of its "
            "displacement)",
        )
    if velocity["offset"] != 0.0:
        problems.add(
            f"{where_v}.offset",
            f"{velocity['offset']!r}; allowed: 0.0 (the wall's velocity is the rate of its displacement)",
        )
    area, p_amb = piston["area"], piston["ambient_pressure"]
    factor = end_sign(end) * a * area
    if not math.isfinite(factor * p_amb) or not math.isfinite(factor):
        problems.add(
            "piston.area",
            f"{area!r} x piston.ambient_pressure {p_amb!r} (x the wall displacement factor "
            f"{a!r}) overflows: the ambient force is not a finite number; allowed: a finite "
            "force",
        )
        return
    where_f = f"connections[{index['structure.force']}]"
    axis = f" x fluid.wall_displacement factor {a!r}" if a != 1.0 else ""
    if not _agree(force["factor"], factor):
        problems.add(
            f"{where_f}.factor",
            f"{force['factor']!r} contradicts piston.area = {area!r}; allowed: "
            f"{factor!r} ({end_sign(end):+g}{axis} x piston.area: the gas at the {end} "
            "end pushes the piston away from itself); give the area once, in piston.area",
        )
    elif not _agree(force["offset"], -factor * p_amb):
        problems.add(
            f"{where_f}.offset",
            f"{force['offset']!r} contradicts piston.ambient_pressure = {p_amb!r}; "
            f"allowed: {-factor * p_amb!r} (-factor x piston.ambient_pressure); give "
            "the ambient pressure once, in piston.ambient_pressure",
        )


def _agree(value: float, expected: float) -> bool:
    return math.isclose(value, expected, rel_tol=_AGREE)


def check_step(t0: float, t1: float, step: float, problems: Problems) -> None:
    """A whole number of coupling steps, at most :data:`MAX_COUPLING_STEPS`, each resolved by the
    floating-point times of the run."""
    n = (t1 - t0) / step
    if n > MAX_COUPLING_STEPS:
        problems.add(
            "coupling.step",
            f"{step!r} makes {n:.3g} coupling steps of end_time - start_time = "
            f"{t1 - t0!r}; allowed: at most {MAX_COUPLING_STEPS:.0e} steps, i.e. a step "
            f">= {(t1 - t0) / MAX_COUPLING_STEPS:.3g} s",
        )
        return
    resolution = math.ulp(max(abs(t0), abs(t1))) / _TIME_RESOLUTION
    if step < resolution:
        problems.add(
            "coupling.step",
            f"{step!r} is below what the times of the run resolve (their precision near "
            f"{max(abs(t0), abs(t1))!r} s is {math.ulp(max(abs(t0), abs(t1))):.3g} s); "
            f"allowed: a step >= {resolution:.3g} s, or times nearer to 0",
        )
        return
    if whole_steps(t0, t1, step) is None:
        near = max(1, round(n))
        problems.add(
            "coupling.step",
            f"{step!r} does not divide end_time - start_time = {t1 - t0!r} into whole "
            f"steps ({n:.6g}); allowed: e.g. {(t1 - t0) / near!r} ({near} steps)",
        )


def check_step_control(coupling: dict[str, Any], problems: Problems) -> None:
    """The first step within the controller's bounds."""
    control = coupling.get("step_control")
    if not control or not control.get("min_step", 0.0) <= control.get("max_step", math.inf):
        return
    step = coupling["step"]
    if not control["min_step"] <= step <= control["max_step"]:
        problems.add(
            "coupling.step",
            f"{step!r} is outside coupling.step_control's bounds; allowed: "
            f"{control['min_step']!r} ... {control['max_step']!r} (min_step ... max_step)",
        )


def check_times(scenario: dict[str, Any], problems: Problems) -> None:
    """A whole number of coupling steps, snapshots inside the run; the guard's default displacement."""
    t0, t1 = scenario.get("start_time"), scenario.get("end_time")
    coupling = scenario.get("coupling")
    if t0 is None or t1 is None:
        return
    if not t1 > t0:
        problems.add("end_time", f"{t1!r} must be > start_time = {t0!r}")
        return
    if not math.isfinite(t1 - t0):
        problems.add(
            "end_time",
            f"{t1!r}: end_time - start_time ({t0!r}) is not a finite number; allowed: a run of finite length",
        )
        return
    if coupling is not None and "step" in coupling:
        check_step(t0, t1, coupling["step"], problems)
        check_step_control(coupling, problems)
    output = scenario.get("output", {})
    for i, ts in enumerate(output.get("snapshot_times", [])):
        if not t0 <= ts <= t1:
            problems.add(f"output.snapshot_times[{i}]", f"{ts!r} is outside the run; allowed: {t0!r} ... {t1!r}")
    guard = coupling.get("guard", {}) if coupling else {}
    if guard.get("max_displacement") is None and "fluid" in scenario and coupling is not None:
        tube = scenario["fluid"]["tube"]
        guard["max_displacement"] = tube["x_right"] - tube["x_left"]
