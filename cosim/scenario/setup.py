"""A resolved scenario as frozen values, built in one place and read by everything downstream.

:func:`cosim.scenario.resolve_data` checks a scenario mapping against the schema (:mod:`.schema`)
and the rules across its keys (:mod:`.rules`), every problem at once, and :func:`build_scenario`
then turns the resolved mapping into a :class:`Scenario` of the values below. The plan, the
master, the guard, the energy balance, the stability figures, the cost estimate, the plan report
and the studies read these values, never the mapping: each quantity is read from one place (the
step count, the piston area, the ambient force, the guard's bounds), and where two keys state one
quantity (``piston.area`` and the force connection's factor) the rules have refused any
contradiction before anything was built.

Every check that needs no FMU is made before a :class:`Scenario` exists, so a run that has one
fails only on what its FMUs say (:mod:`cosim.plan`) or on what happens while it runs.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass, fields
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import yaml

from ..coupled import Transform
from ..scene import COUPLING_MODES, STRUCTURE_EFFECTS, CouplingMode
from ..strategies import STRATEGIES, Strategy
from . import fluid_options, planar_options
from .auto_strategy import AUTO, AUTO_OPTIONS
from .schema import BUILTIN_STRUCTURE, is_fmu_path, piston_end


def whole_steps(t0: float, t1: float, H: float) -> int | None:
    """The number of coupling steps of ``H`` in ``[t0, t1]``, or None when it is not a whole number."""
    n = (t1 - t0) / H
    if not math.isfinite(n):
        return None
    k = round(n)
    if k < 1 or abs(n - k) > 1e-9 * max(1.0, n):
        return None
    return k


def frozen(value: Any) -> Any:
    """``value`` with its mappings read-only and its lists tuples (a frozen value shares nothing)."""
    if isinstance(value, Mapping):
        return MappingProxyType({key: frozen(item) for key, item in value.items()})
    if isinstance(value, (list, tuple)):
        return tuple(frozen(item) for item in value)
    return value


def thawed(value: Any) -> Any:
    """The plain ``dict``/``list`` form of a :func:`frozen` value (for JSON and YAML)."""
    if isinstance(value, Mapping):
        return {key: thawed(item) for key, item in value.items()}
    if isinstance(value, tuple):
        return [thawed(item) for item in value]
    return value


@dataclass(frozen=True)
class Timing:
    """The tick grid ``t_n = t0 + n H``, ``n = 0 .. n_steps``, never accumulated."""

    t0: float
    t1: float
    H: float
    n_steps: int

    def time(self, n: int) -> float:
        return self.t0 + n * self.H


@dataclass(frozen=True)
class Region:
    """A piecewise-constant gas state on ``[x_start, x_end]``."""

    x_start: float
    x_end: float
    rho: float
    u: float
    p: float


@dataclass(frozen=True)
class FluidSetup:
    """The gas in the tube, and the configuration the fluid FMU gets (its ``config`` parameter)."""

    x_left: float
    x_right: float
    left: str  #: "piston" or "fixed"
    right: str
    regions: tuple[Region, ...]
    gamma: float
    n_particles: int
    effects: Mapping[str, Mapping[str, Any]]  #: the named effects with their parameters
    #: the fluid FMU's configuration (``fluid.FluidConfig.from_mapping`` reads it; in 2D
    #: ``fluid.planar.PlanarConfig.from_mapping``)
    config_json: str
    dimension: int = 1  #: 1: the tube as a line; 2: a straight channel in the plane
    channel_rows: int = 1  #: particle rows across the channel (1 in 1D)

    @property
    def fmu_name(self) -> str:
        """The project's fluid FMU that computes this gas."""
        return planar_options.FLUID_FMUS[self.dimension]

    @property
    def particles(self) -> int:
        """The number of particles: ``n_particles`` along the tube times the rows across it."""
        return self.n_particles * self.channel_rows

    @property
    def length(self) -> float:
        return self.x_right - self.x_left

    @property
    def piston_end(self) -> str | None:
        """``"left"``/``"right"``: the end that is a piston in the scenario (None: a rigid tube)."""
        return "left" if self.left == "piston" else "right" if self.right == "piston" else None

    def region_at(self, end: str) -> Region:
        """The gas region next to the tube end ``end``."""
        return self.regions[0] if end == "left" else self.regions[-1]

    def config(self) -> dict[str, Any]:
        """A fresh copy of the fluid FMU's configuration mapping."""
        return json.loads(self.config_json)

    def energy_per_area(self) -> float:
        """``sum (p / (gamma - 1) + rho u^2 / 2) (x_end - x_start)`` [J/m2] of the initial regions."""
        return sum((r.p / (self.gamma - 1.0) + 0.5 * r.rho * r.u * r.u) * (r.x_end - r.x_start) for r in self.regions)


@dataclass(frozen=True)
class Interface:
    """The piston face: its tube end, its area, the pressure behind it, and the three connections.

    The rules have made them agree: the force connection is ``force = s a A (p - p_ambient)``
    with ``s = -1`` at the left end (the gas pushes the piston towards -x), ``+1`` at the right,
    and ``a`` the wall-displacement connection's factor (the structure's axis and unit against
    the tube's: its sign is ``StructureSetup.orientation``), and the wall velocity is ``a`` times
    the structure's velocity.
    """

    end: str
    area: float
    ambient_pressure: float
    force: Transform  #: structure.force = factor * fluid.wall_pressure + offset
    wall_displacement: Transform  #: fluid.wall_displacement = factor * structure.displacement + offset
    wall_velocity: Transform  #: fluid.wall_velocity = factor * structure.velocity + offset

    @property
    def ambient_force(self) -> float:
        """``F_amb``: the ambient pressure's constant part of the force (the force connection's offset)."""
        return self.force.offset

    def connections(self) -> dict[str, Transform]:
        """Target -> transform, as the coupled system takes them."""
        return {
            "structure.force": self.force,
            "fluid.wall_displacement": self.wall_displacement,
            "fluid.wall_velocity": self.wall_velocity,
        }


@dataclass(frozen=True)
class ParameterRole:
    """How one structure-effect value reaches the structure FMU."""

    effect: str
    role: str
    value: float
    fmu_name: str | None  #: the FMU parameter set, or None when the FMU has none for the role
    named: bool  #: the effect is named in the scene (else the value is its "off" value, 0)


@dataclass(frozen=True)
class StructureSetup:
    """The structure FMU behind the piston, its variables, its parameters and the scene's effects."""

    fmu: str  #: as written: "builtin", a project FMU's name or a file
    project_fmu: str | None  #: the project FMU it names (``c_structure``), else None
    path: Path | None  #: the FMU file it names (absolute), else None
    variables: Mapping[str, str | None]  #: role -> the FMU's variable (acceleration may be None)
    parameters: Mapping[str, Any]  #: under the FMU's own names, besides those of the effects
    effects: Mapping[str, Mapping[str, Any]]  #: the named effects with their parameters
    parameter_roles: tuple[ParameterRole, ...]  #: every role of every structure effect
    #: "linear" or "constant": how the FMU uses its force input over a step; None for a foreign FMU
    #: whose scenario does not say (the plan decides from the flags the FMU declares)
    input_hold: str | None
    tolerance: float | None  #: relative tolerance given at setup; None: the FMU's DefaultExperiment's
    energies: Mapping[str, str]  #: energy term (kinetic, potential, dissipated) -> the FMU output reporting it
    mass_parameter: str | None  #: the FMU parameter holding the mass (:func:`_mass_parameter`)
    orientation: str  #: "along_x" or "against_x": the FMU's axis against the tube's x
    rest_position: float  #: the FMU's displacement with its spring relaxed and the piston at its tube end

    @property
    def builtin(self) -> bool:
        return self.fmu == BUILTIN_STRUCTURE

    @property
    def has_acceleration(self) -> bool:
        return self.variables["acceleration"] is not None

    @property
    def mass(self) -> float | None:
        """The mass parameter's value when the scenario sets it to a positive number, else None."""
        mass = self.parameters.get(self.mass_parameter) if self.mass_parameter is not None else None
        if isinstance(mass, (int, float)) and not isinstance(mass, bool) and mass > 0:
            return float(mass)
        return None


@dataclass(frozen=True)
class GuardSetup:
    """The divergence guard's thresholds (``coupling.guard``; None: that test is off)."""

    max_displacement: float
    max_pressure: float | None
    max_force: float | None
    max_interface_energy: float | None
    max_energy_error: float | None
    warn_energy_error: float | None


@dataclass(frozen=True)
class CouplingSetup:
    """How the sides are coupled: the mode, the strategy that runs and its options, the guard."""

    mode: type[CouplingMode]
    strategy: str  #: the strategy that runs (``fluid_only`` with mode none, whatever was asked)
    options: Mapping[str, Any]  #: its options
    requested_strategy: str  #: ``coupling.strategy`` as the scenario gives it
    wall_motion: str  #: the fluid FMU's wall path between communication points
    guard: GuardSetup
    step_control: Mapping[str, Any] | None = None  #: ``coupling.step_control`` (None: the step is fixed)

    def make_strategy(self) -> Strategy:
        if self.strategy == AUTO:
            raise ValueError(
                f"coupling.strategy {AUTO!r} is chosen by the plan (cosim.plan.build_plan), not made from the scenario"
            )
        return STRATEGIES[self.strategy](**thawed(self.options))


@dataclass(frozen=True)
class OutputSetup:
    """What is written and where."""

    file: str | None
    snapshot_times: tuple[float, ...]
    record_every: int
    flush_seconds: float
    fmu_log: tuple[str, ...]  #: FMU debug-log categories: () off, ("all",) every category


@dataclass(frozen=True, eq=False)
class Scenario:
    """A resolved scenario: the typed values, and ``data``, the resolved mapping they came from.

    ``data`` (defaults filled, overrides applied) is the scenario's record: it is dumped into the
    results file (:meth:`to_yaml`) and hashed (:attr:`digest`); code reads the typed values.
    """

    data: Mapping[str, Any]
    source: str
    base_dir: Path
    path: Path | None
    name: str
    timing: Timing
    fluid: FluidSetup
    interface: Interface | None  #: None for a rigid tube
    structure: StructureSetup | None  #: None when the scenario has no structure section
    coupling: CouplingSetup
    output: OutputSetup

    def mapping(self) -> dict[str, Any]:
        """A plain copy of :attr:`data` (for JSON, YAML, or a new scenario with changes)."""
        return thawed(self.data)

    def to_yaml(self) -> str:
        return dump_yaml(self.mapping())

    @cached_property
    def digest(self) -> str:
        return scenario_hash(self.mapping())

    @property
    def has_structure(self) -> bool:
        return self.structure is not None

    @property
    def uses_structure(self) -> bool:
        """The coupling mode loads a structure FMU (``none`` never does)."""
        return self.coupling.mode.needs_structure


def dump_yaml(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def scenario_hash(data: Any) -> str:
    """SHA-256 of the canonical JSON of a resolved scenario (studies cache their runs by it)."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def build_scenario(
    data: dict[str, Any],
    source: str = "scenario",
    base_dir: str | os.PathLike[str] | None = None,
    path: Path | None = None,
) -> Scenario:
    """The typed :class:`Scenario` of a mapping the schema and the rules have accepted."""
    base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
    mode = COUPLING_MODES[data["coupling"]["mode"]]
    end = piston_end(data)
    structure = _structure(data["structure"], base_dir) if "structure" in data else None
    interface = _interface(end, data) if end is not None and "piston" in data else None
    name = data.get("name") or (Path(path).stem if path is not None else "run")
    return Scenario(
        data=frozen(data),
        source=source,
        base_dir=base_dir,
        path=path,
        name=name,
        timing=_timing(data),
        fluid=_fluid(data["fluid"], end, mode),
        interface=interface,
        structure=structure,
        coupling=_coupling(data["coupling"], mode),
        output=_output(data["output"]),
    )


def _timing(data: Mapping[str, Any]) -> Timing:
    t0, t1, H = data["start_time"], data["end_time"], data["coupling"]["step"]
    n_steps = whole_steps(t0, t1, H)
    assert n_steps is not None, "the rules refuse a step that does not divide the run"
    return Timing(t0, t1, H, n_steps)


def _fluid(fluid: dict[str, Any], end: str | None, mode: type[CouplingMode]) -> FluidSetup:
    planar = fluid["dimension"] == 2
    if planar:  # its piston stays at rest when the coupling does not use it: the inputs stay 0
        config = planar_options.planar_config_mapping(fluid)
    else:
        config = fluid_options.fluid_config_mapping(fluid)
    if end is not None and not mode.needs_structure and not planar:
        config[f"{end}_wall"] = "fixed"  # a piston the coupling does not use is a fixed wall
    tube = fluid["tube"]
    return FluidSetup(
        x_left=tube["x_left"],
        x_right=tube["x_right"],
        left=fluid["left"],
        right=fluid["right"],
        regions=tuple(Region(**r) for r in fluid["regions"]),
        gamma=fluid["gamma"],
        n_particles=fluid["n_particles"],
        effects=frozen(fluid["effects"]),
        config_json=json.dumps(config, sort_keys=True),
        dimension=fluid["dimension"],
        channel_rows=planar_options.channel_rows(fluid) if planar else 1,
    )


def _connection(data: dict[str, Any], target: str) -> Transform:
    """The transform of the connection feeding ``target`` in a resolved scenario mapping."""
    conn = next(c for c in data["connections"] if c["to"] == target)
    return Transform(conn["factor"], conn["offset"])


def _interface(end: str, data: dict[str, Any]) -> Interface:
    piston = data["piston"]
    return Interface(
        end=end,
        area=piston["area"],
        ambient_pressure=piston["ambient_pressure"],
        force=_connection(data, "structure.force"),
        wall_displacement=_connection(data, "fluid.wall_displacement"),
        wall_velocity=_connection(data, "fluid.wall_velocity"),
    )


def _structure(structure: dict[str, Any], base_dir: Path) -> StructureSetup:
    fmu = structure["fmu"]
    project = fmu if fmu != BUILTIN_STRUCTURE and not is_fmu_path(fmu) else None
    path = None
    if is_fmu_path(fmu):
        path = Path(fmu).expanduser()
        path = path if path.is_absolute() else (base_dir / path).resolve()
    return StructureSetup(
        fmu=fmu,
        project_fmu=project,
        path=path,
        variables=frozen(structure["variables"]),
        parameters=frozen(structure["parameters"]),
        effects=frozen(structure["effects"]),
        parameter_roles=parameter_roles(structure),
        input_hold=structure.get("input_hold"),
        tolerance=structure["tolerance"],
        energies=frozen(structure["energies"]),
        mass_parameter=_mass_parameter(structure),
        orientation=structure.get("orientation", "along_x"),
        rest_position=structure.get("rest_position", 0.0),
    )


def _mass_parameter(structure: dict[str, Any]) -> str | None:
    """The FMU parameter holding the mass: the builtin FMU's ``mass``; a foreign FMU's
    ``parameter_names.mass``, else ``mass`` when ``structure.parameters`` sets one of that name."""
    if structure["fmu"] == BUILTIN_STRUCTURE:
        return "mass"
    return structure["parameter_names"].get("mass") or ("mass" if "mass" in structure["parameters"] else None)


def parameter_roles(structure: dict[str, Any]) -> tuple[ParameterRole, ...]:
    """Every parameter role of the structure effects: its value and the FMU parameter it sets (the
    builtin FMU's own name; for a foreign FMU the one ``structure.parameter_names`` gives)."""
    builtin = structure["fmu"] == BUILTIN_STRUCTURE
    names = structure["parameter_names"]
    rows = []
    for effect, cls in STRUCTURE_EFFECTS.items():
        params = structure["effects"].get(effect)
        for role, value in cls.fmu_parameters(params).items():
            # a foreign FMU gets only the roles mapped to its parameters; its own values stand otherwise
            fmu_name = role if builtin else names.get(role)
            rows.append(ParameterRole(effect, role, value, fmu_name, params is not None))
    return tuple(rows)


def _coupling(coupling: dict[str, Any], mode: type[CouplingMode]) -> CouplingSetup:
    requested = coupling["strategy"]
    strategy = requested if mode.needs_structure else "fluid_only"
    declared = AUTO_OPTIONS if strategy == AUTO else STRATEGIES[strategy].options
    options = {key: coupling[key] for key in declared}
    guard = GuardSetup(**{f.name: coupling["guard"][f.name] for f in fields(GuardSetup)})
    control = coupling.get("step_control")
    return CouplingSetup(
        mode=mode,
        strategy=strategy,
        options=frozen(options),
        requested_strategy=requested,
        wall_motion=coupling["wall_motion"],
        guard=guard,
        step_control=frozen(control) if control is not None else None,
    )


def _output(output: dict[str, Any]) -> OutputSetup:
    return OutputSetup(
        file=output.get("file"),
        snapshot_times=tuple(float(t) for t in output["snapshot_times"]),
        record_every=output["record_every"],
        flush_seconds=output["flush_seconds"],
        fmu_log=tuple(output["fmu_log"]),
    )
