"""From a resolved scenario to a run plan: the FMUs it needs, their variables and parameters.

The plan is assembled from the typed scenario (:class:`cosim.scenario.Scenario`): the fluid FMU
gets the configuration of the scene's fluid (only the effects it names); a structure FMU is
built, loaded and checked only when the coupling mode needs one (``none`` never touches it); the
structure effects become that FMU's parameters (an effect not named sets its parameters to 0);
the coupling mode chooses the coupled system (``one_way`` holds the fluid's wall) and ``none``
runs ``fluid_only``; ``coupling.strategy: auto`` is resolved here, once the structure's mass is
known (:mod:`.strategy_choice`).

Everything here happens before any FMU is instantiated: a plan that cannot run (a variable the
FMU lacks, a parameter it does not have, a strategy needing a capability it does not declare)
stops with all its problems listed and nothing started.  With ``build=False`` (``cosim plan``)
nothing is built either: a project FMU that is not built yet is checked against its interface
table (:mod:`fmus.specs`), which is what its build will write.
"""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from fmus import build as fmu_build

from .. import step_control
from ..coupled import CoupledSystem
from ..coupling_error import FLUID_OUTPUTS_READ, why_not_estimated
from ..errors import CapabilityError, ScenarioError
from ..fmi import FMU
from ..scenario import Scenario
from ..scenario.auto_strategy import AUTO
from ..scenario.schema import FLUID_INPUTS, FLUID_OUTPUTS, OPTIONAL_FLUID_OUTPUTS
from ..strategies import STRATEGIES, Requirements, Strategy
from ..structure_energy import StructureEnergy
from . import fmu_settings
from .energy import mass_of, structure_energy
from .parameter_values import check_parameter_values
from .resources import check_memory
from .strategy_choice import StrategyChoice, choose_strategy
from .unbuilt import PlanFMU, UnbuiltFMU

FLUID_FMU = "fsi_fluid"
STRUCTURE_FMU = "fsi_structure"


@dataclass
class SidePlan:
    """One FMU to load: its file, the interface variables by role, its parameters."""

    label: str
    fmu: PlanFMU  #: a :class:`cosim.fmi.FMU`, or an :class:`UnbuiltFMU` when planning without building
    inputs: list[str]
    outputs: list[str]
    parameters: dict[str, Any]
    diagnostics: list[str] = field(default_factory=list)
    origin: str = ""  #: where the FMU comes from, for ``cosim plan``
    tolerance: float | None = None  #: relative tolerance given at setup (None: toleranceDefined false)
    interpolated_inputs: list[str] = field(default_factory=list)  #: inputs the master ramps over each step
    input_hold: str = "constant"  #: how the FMU sees its inputs over a step: 'linear' or 'constant'
    log_categories: tuple[str, ...] | None = None  #: FMU debug logging: None off (status categories only), () all

    def describe(self) -> str:
        return f"{self.label}: {self.fmu.path} ({self.fmu.name})"


@dataclass
class RunPlan:
    """A scenario's FMUs, checked against it; the strategy that will run."""

    scenario: Scenario
    strategy: Strategy
    fluid: SidePlan
    structure: SidePlan | None
    notes: list[str] = field(default_factory=list)  #: what the scene asked for that an FMU cannot do, unused keys
    structure_mass: float | None = None  #: the structure's mass when the scenario or the FMU states it
    structure_energy: StructureEnergy | None = None  #: where the structure's energies come from
    strategy_choice: StrategyChoice | None = None  #: how ``coupling.strategy: auto`` chose (None: named)

    @property
    def sides(self) -> list[SidePlan]:
        return [s for s in (self.fluid, self.structure) if s is not None]

    @property
    def fluid_wall_path(self) -> str:
        """How the fluid moves its wall between the points it is given: its ``wall_motion`` when it
        has that parameter, else ``"linear"`` (the fluid FMU contract's default)."""
        return str(self.fluid.parameters.get("wall_motion", "linear"))

    @property
    def n_steps(self) -> int:
        return self.scenario.timing.n_steps

    @property
    def system_class(self) -> type[CoupledSystem]:
        """The coupled system the master builds: the coupling mode's."""
        return self.scenario.coupling.mode.system_class

    def close(self) -> None:
        for side in self.sides:
            side.fmu.close()


def builtin_fmu(name: str) -> Path:
    """The project's FMU ``name``, built or rebuilt when its sources changed (``fmus.build``)."""
    return Path(fmu_build.ensure_fmu(name))


def project_fmu(name: str, build: bool) -> tuple[PlanFMU, str]:
    """``(FMU, origin)``: built on demand (``build``), or as it stands and what a run would do."""
    if build:
        return FMU(builtin_fmu(name)), "project FMU (built from the current sources)"
    path = fmu_build.default_build_dir() / f"{name}.fmu"
    if fmu_build.is_up_to_date(name):
        return FMU(path), "project FMU, built and up to date"
    why = "its sources changed" if path.is_file() else "not built yet"
    return UnbuiltFMU(name, path), f"project FMU, to be built before the run ({why})"


def build_plan(
    scenario: Scenario,
    fluid_fmu: str | os.PathLike[str] | None = None,
    snapshot_file: str | os.PathLike[str] | None = None,
    extra_parameters: Mapping[str, Mapping[str, Any]] | None = None,
    build: bool = True,
) -> RunPlan:
    """Load the FMUs' descriptions the scene needs and check the scenario against them; raise before
    anything runs.

    ``fluid_fmu`` replaces the project's fluid FMU (tests use a stand-in; a foreign structure FMU
    is named in the scenario itself); ``extra_parameters`` = ``{"fluid": {...}, "structure": {...}}``
    adds parameters; ``build=False`` builds nothing (see the module docstring).
    """
    check_memory(scenario)
    coupling = scenario.coupling
    extra = extra_parameters or {}
    problems: list[str] = []
    notes: list[str] = []
    fluid: PlanFMU
    if fluid_fmu is not None:
        fluid, fluid_origin = FMU(fluid_fmu), "given to the master"
    else:
        fluid, fluid_origin = project_fmu(scenario.fluid.fmu_name, build)
    times = scenario.output.snapshot_times
    fluid_params = {
        "config": scenario.fluid.config_json,
        "snapshot_times": ", ".join(repr(float(t)) for t in times),
        "snapshot_file": str(snapshot_file) if snapshot_file and times else "",
    }
    _wall_motion(fluid, coupling.wall_motion, fluid_params, notes)
    fluid_params.update(extra.get("fluid", {}))
    fluid_plan = _side(
        fluid,
        "fluid",
        list(FLUID_INPUTS),
        list(FLUID_OUTPUTS) + _optional_outputs(fluid, scenario, notes),
        fluid_params,
        problems,
        lambda name: f"fluid FMU {fluid.path.name}",
    )
    fluid_plan.origin = fluid_origin
    fluid_plan.tolerance = fluid.default_tolerance

    structure_plan: SidePlan | None = None
    energy: StructureEnergy | None = None
    if scenario.uses_structure:
        structure_plan, energy = _structure_side(scenario, extra, problems, notes, build)
    elif scenario.has_structure:
        notes.append(
            "the structure section is not used: coupling.mode is 'none' (rigid walls), so no structure "
            "FMU is built, loaded or instantiated"
        )
    if problems:
        raise ScenarioError(problems, f"{scenario.source} against its FMUs")
    if coupling.strategy != coupling.requested_strategy:
        notes.append(
            f"coupling.strategy {coupling.requested_strategy!r} is not used: coupling.mode 'none' runs "
            "the fluid alone (fluid_only)"
        )
    sides = [p for p in (fluid_plan, structure_plan) if p is not None]
    mass = None
    if structure_plan is not None:
        assert scenario.structure is not None, "a structure side comes from the structure section"
        mass = mass_of(scenario.structure, structure_plan.fmu, structure_plan.parameters)[0]
    choice = None
    if coupling.strategy == AUTO:
        choice = choose_strategy(scenario, mass, sides)
        scenario = choice.applied_to(scenario)
        coupling = scenario.coupling
    strategy = coupling.make_strategy()
    if coupling.step_control is not None:
        control = coupling.step_control
        notes.append(
            f"coupling.step_control: the step adapts from {scenario.timing.H:g} s within "
            f"[{control['min_step']:g}, {control['max_step']:g}] s to {step_control.describe(control)} (a step "
            "over its share is redone from the FMUs' saved state when both can save it, else kept); the step "
            "counts and costs planned are those of the first step"
        )
        if getattr(strategy, "predictor", None) == "none" and coupling.strategy != "implicit":
            notes.append(
                "coupling.step_control with coupling.predictor none: the fluid's wall lags the structure by one "
                "step, and every change of the step compresses or stretches the lagged wall path in time, an error "
                "a smaller step does not reduce; a predictor (first_order, second_order) has none"
            )
    _check_capabilities(strategy, sides, coupling.step_control is not None)
    fmu_settings.log_categories(scenario.output.fmu_log, sides, notes)
    displacement = coupling.step_control is not None and "displacement" in step_control.criteria(coupling.step_control)
    unestimated = why_not_estimated(scenario, mass) if displacement else ""
    if unestimated:
        raise ScenarioError(
            [
                f"coupling.step_control.tolerance: the displacement criterion needs the coupling error estimate, "
                f"which this run cannot make: {unestimated}; allowed: energy_tolerance alone (it needs no "
                "model of the structure), or no coupling.step_control (a fixed step)"
            ],
            f"{scenario.source} against its FMUs",
        )
    return RunPlan(scenario, strategy, fluid_plan, structure_plan, notes, mass, energy, choice)


def _optional_outputs(fluid: PlanFMU, scenario: Scenario, notes: list[str]) -> list[str]:
    """The optional fluid outputs the FMU has (Real outputs of those names); a note on a two-way
    piston run for each it lacks, saying what the run does without it."""
    present = []
    for name in OPTIONAL_FLUID_OUTPUTS:
        var = fluid.variables.get(name)
        if var is not None and var.causality == "output" and var.type == "Real":
            present.append(name)
        elif scenario.interface is not None and scenario.coupling.mode.moves_wall:
            notes.append(f"the fluid FMU '{fluid.name}' has no Real output {name!r}: {FLUID_OUTPUTS_READ[name]}")
    return present


def _wall_motion(fluid: PlanFMU, motion: str, fluid_params: dict[str, Any], notes: list[str]) -> None:
    """``coupling.wall_motion`` as the fluid FMU's parameter ``wall_motion``, when it has one."""
    if "wall_motion" in fluid.variables:
        fluid_params["wall_motion"] = motion
    else:
        notes.append(
            f"coupling.wall_motion {motion!r} is not applied: the fluid FMU '{fluid.name}' has no "
            "wall_motion parameter (its own wall path between communication points applies)"
        )


def _structure_side(
    scenario: Scenario,
    extra: Mapping[str, Mapping[str, Any]],
    problems: list[str],
    notes: list[str],
    build: bool,
) -> tuple[SidePlan, StructureEnergy]:
    st = scenario.structure
    assert st is not None, "a scenario whose coupling uses a structure has a structure section"
    if st.project_fmu is not None:
        fmu, origin = project_fmu(st.project_fmu, build)
        origin = f"{origin}, named in structure.fmu; used as a foreign FMU"
    elif st.path is not None:
        if not st.path.is_file():
            raise ScenarioError([f"structure.fmu: no such file {st.path}"], scenario.source)
        fmu, origin = FMU(st.path), "foreign FMU (structure.fmu)"
    else:
        fmu, origin = project_fmu(STRUCTURE_FMU, build)
    roles = st.variables
    force = _required(roles, "force")
    outputs = [_required(roles, "displacement"), _required(roles, "velocity")]
    outputs += [_required(roles, "acceleration")] if st.has_acceleration else []
    params = dict(st.parameters)
    settable = _settable(fmu)
    unmapped = [row for row in st.parameter_roles if row.fmu_name is None and row.named]
    if unmapped:
        notes.append(
            f"structure.effects on the foreign FMU '{fmu.name}': "
            f"{', '.join(f'{r.role} = {r.value:g}' for r in unmapped)} not set (no structure.parameter_names "
            "for them): the FMU's own parameters apply"
        )
    for row in st.parameter_roles:
        if row.fmu_name is None:
            continue
        if row.fmu_name not in settable:
            problems.append(
                f"structure.parameter_names.{row.role}: FMU '{fmu.name}' has no parameter "
                f"{row.fmu_name!r}{_near(row.fmu_name, settable)}; its parameters: {', '.join(settable)}"
            )
            continue
        params[row.fmu_name] = row.value
    params.update(extra.get("structure", {}))
    if st.builtin and scenario.coupling.mode.moves_wall:
        _check_initial_wall(scenario, params, fmu, problems)
    if st.mass_parameter is not None and st.mass_parameter not in settable:
        problems.append(
            f"structure.parameter_names.mass: FMU '{fmu.name}' has no parameter {st.mass_parameter!r}"
            f"{_near(st.mass_parameter, settable)}; its parameters: {', '.join(settable)}"
        )
    role_of = {name: role for role, name in roles.items() if name}
    set_by = {
        row.fmu_name: f"structure.effects.{row.effect} (FMU parameter {row.fmu_name})"
        for row in st.parameter_roles
        if row.fmu_name is not None and row.fmu_name not in st.parameters
    }
    side = _side(
        fmu,
        "structure",
        [force],
        outputs,
        params,
        problems,
        lambda name: f"structure.variables.{role_of[name]}",
        set_by,
    )
    side.origin = origin
    side.tolerance = st.tolerance if st.tolerance is not None else fmu.default_tolerance
    if force in fmu.variables:
        fmu_settings.input_hold(side, st, fmu, force, notes)
    energy = structure_energy(st, fmu, params, problems)
    side.diagnostics += [name for name in energy.outputs.values() if name not in side.diagnostics + side.outputs]
    return side, energy


def _required(roles: Mapping[str, str | None], role: str) -> str:
    """The variable of a role the schema requires (only ``acceleration`` may be null)."""
    name = roles[role]
    assert name is not None, f"structure.variables.{role} is required"
    return name


def initial_wall_problem(scenario: Scenario, q0: float, where: str) -> str | None:
    """Why a structure starting at displacement ``q0`` cannot run (None when it can).

    The fluid's wall starts at its configured tube end whatever the structure does: the fluid is
    initialised first (the structure's initial force comes from its wall pressure), so a wall
    displacement ``factor q0 + offset != 0`` (the ``fluid.wall_displacement`` connection) would make
    the wall jump over the first step. Refused, with what to say instead: the rest position of an
    FMU that outputs an absolute position, or how to start displaced.
    """
    assert scenario.interface is not None and scenario.structure is not None, "a scene with a piston and a structure"
    conn = scenario.interface.wall_displacement
    wall = conn(q0)
    fluid = scenario.fluid
    if abs(wall) <= 1e-12 * fluid.length:
        return None
    end = fluid.piston_end
    tube_key = f"fluid.tube.x_{end}"
    x_end = fluid.x_left if end == "left" else fluid.x_right
    region = "fluid.regions[0].x_start" if end == "left" else f"fluid.regions[{len(fluid.regions) - 1}].x_end"
    moved = x_end + wall
    absolute = (
        ""
        if scenario.structure.builtin
        else f"if {q0!r} is where the FMU puts the piston at rest at its tube end (an FMU that outputs an absolute "
        f"position), say so: structure.rest_position = {q0!r}; "
    )
    return (
        f"{where}: {q0!r} m would start the gas's wall {wall:g} m from its configured position ({tube_key} = "
        f"{x_end!r}) while the gas starts at that tube end: the wall would jump over the first step. "
        f"Allowed: an initial wall displacement of 0 (factor * displacement + offset of the "
        f"fluid.wall_displacement connection); {absolute}to start the piston displaced, put the tube end where the "
        f"piston starts ({tube_key} = {moved!r} and {region} = {moved!r}) and give the fluid.wall_displacement "
        f"connection the offset {conn.offset - wall!r}"
    )


def _check_initial_wall(scenario: Scenario, params: Mapping[str, Any], fmu: PlanFMU, problems: list[str]) -> None:
    """The builtin structure's ``x0`` (scenario or FMU start value) must leave the gas's wall in place."""
    var = fmu.variables.get("x0")
    x0 = params.get("x0", float(var.start) if var is not None and var.start is not None else 0.0)
    if isinstance(x0, (int, float)) and not isinstance(x0, bool):
        problem = initial_wall_problem(scenario, float(x0), "structure.parameters.x0")
        if problem:
            problems.append(problem)


def _settable(fmu: PlanFMU) -> list[str]:
    return [
        n
        for n, v in fmu.variables.items()
        if v.causality in ("parameter", "input") or (v.causality == "local" and v.variability in ("fixed", "tunable"))
    ]


def _near(name: str, names: Sequence[str]) -> str:
    near = difflib.get_close_matches(name, names, n=1)
    return f" (did you mean {near[0]!r}?)" if near else ""


def _side(
    fmu: PlanFMU,
    label: str,
    inputs: list[str],
    outputs: list[str],
    parameters: dict[str, Any],
    problems: list[str],
    where: Callable[[str], str],
    set_by: Mapping[str, str] | None = None,
) -> SidePlan:
    """The plan of one FMU: its interface variables, parameters (names and values against its
    declarations; ``set_by`` names the scenario key of a parameter another key set) and outputs."""
    for names, causality in ((inputs, "input"), (outputs, "output")):
        for name in names:
            var = fmu.variables.get(name)
            if var is None:
                near = difflib.get_close_matches(name, fmu.names(causality), n=1)
                hint = f"did you mean {near[0]!r}? " if near else ""
                problems.append(
                    f"{where(name)}: FMU '{fmu.name}' has no variable {name!r}; {hint}its {causality}s: "
                    f"{', '.join(fmu.names(causality)) or 'none'}"
                )
            elif var.causality != causality or var.type != "Real":
                problems.append(
                    f"{where(name)}: {fmu.name}.{name} is a {var.causality} {var.type}; allowed: a Real {causality}"
                )
    settable = _settable(fmu)
    for name in parameters:
        if name not in settable:
            near = difflib.get_close_matches(name, settable, n=1)
            hint = f"did you mean {near[0]!r}? " if near else ""
            problems.append(
                f"{label}.parameters.{name}: FMU '{fmu.name}' has no parameter {name!r}; {hint}"
                f"its parameters: {', '.join(n for n in settable if n not in inputs) or 'none'}"
            )
    check_parameter_values(
        fmu,
        label,
        {n: v for n, v in parameters.items() if n in settable},
        problems,
        lambda name: (set_by or {}).get(name, f"{label}.parameters.{name}"),
    )
    interface = set(inputs) | set(outputs)
    diagnostics = [
        n for n, v in fmu.variables.items() if v.causality == "output" and v.type == "Real" and n not in interface
    ]
    return SidePlan(label, fmu, inputs, outputs, parameters, diagnostics)


def _check_capabilities(strategy: Strategy, sides: Sequence[SidePlan], step_control: bool = False) -> None:
    lines = []
    for side in sides:
        missing = strategy.requirements(side.label).missing(side.fmu.capabilities)
        for flag in missing:
            lines.append(
                f"strategy '{strategy.name}' needs {side.fmu.flag_name(flag)}=\"true\" but the {side.label} "
                f"FMU '{side.fmu.name}' ({side.fmu.path.name}) declares it false"
            )
    variable = Requirements(variable_steps=True)
    refusing = [side for side in sides if step_control and variable.missing(side.fmu.capabilities)]
    if refusing:
        flag = refusing[0].fmu.flag_name(variable.missing(refusing[0].fmu.capabilities)[0])
        names = ", ".join(f"the {side.label} FMU '{side.fmu.name}' ({side.fmu.path.name})" for side in refusing)
        verb = "declares" if len(refusing) == 1 else "declare"
        raise CapabilityError(
            f'cannot start the run: coupling.step_control needs {flag}="true" but {names} '
            f"{verb} it false; allowed: no coupling.step_control (a fixed step)"
        )
    if lines:
        ok = [
            name
            for name, cls in STRATEGIES.items()
            if all(not cls().requirements(s.label).missing(s.fmu.capabilities) for s in sides) and name != "fluid_only"
        ]
        lines.append(f"strategies these FMUs support: {', '.join(ok) or 'none'}")
        raise CapabilityError("cannot start the run:\n  - " + "\n  - ".join(lines))
