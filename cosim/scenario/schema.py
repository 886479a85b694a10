"""The scenario schema: every key a scenario file may hold, its default, its range and its meaning.

``docs/reference/scenario.md`` documents the same keys; :func:`reference_table` prints them from this
file (a test keeps the two equal). The strategies' options are the ``options`` their classes
declare, the accelerators' likewise, the fluid's are derived from ``fluid.Param`` declarations
(:mod:`.fluid_options`). Rules across sections (one structure per piston, connections that agree
with the piston, a whole number of coupling steps, ...) live in :mod:`.rules`.
"""

from __future__ import annotations

from typing import Any, Mapping

from fmus.specs import SPECS

from ..coupling_error import FLUID_OUTPUTS_READ
from ..guard import BALANCE_EVERY
from ..spec import ABSENT, REQUIRED, ListOf, MapOf, Node, ParameterValue, Problems, Scalar, Section
from ..spec import reference_table as spec_reference_table
from ..step_control import OPTIONS as STEP_CONTROL
from ..strategies import STRATEGIES
from . import fluid_options, gas_rules, planar_options, scene_nodes
from .auto_strategy import AUTO, AUTO_OPTIONS

#: the project's structure FMU and its role -> variable map (docs/explanation/design.md, FMU interface)
BUILTIN_STRUCTURE = "builtin"
BUILTIN_STRUCTURE_VARIABLES = {
    "force": "force",
    "displacement": "displacement",
    "velocity": "velocity",
    "acceleration": "acceleration",
}
#: the structure's energies the balance needs, and the builtin FMU's outputs of them
STRUCTURE_ENERGY_TERMS = {
    "kinetic": "kinetic energy",
    "potential": "potential (spring) energy",
    "dissipated": "energy dissipated by its damper since the start",
}
BUILTIN_STRUCTURE_ENERGIES = {"kinetic": "kinetic_energy", "potential": "strain_energy", "dissipated": "damping_work"}
#: a structure FMU's axis against the tube's x, and the sign the connections give it
AXES = ("along_x", "against_x")
AXIS_SIGN = {"along_x": 1.0, "against_x": -1.0}
#: the roles the master connects; acceleration may be absent in a foreign FMU (``null``)
STRUCTURE_ROLES = ("force", "displacement", "velocity", "acceleration")
FLUID_INPUTS = ("wall_displacement", "wall_velocity")
FLUID_OUTPUTS = ("wall_pressure",)
#: fluid outputs the master reads when the fluid FMU has them (a Real output of that name): the
#: wall pressure's mean over the last step and the gas density at the wall, which the coupling
#: error estimate takes for the impulse the fluid delivered and for the gas's impedance
#: (:mod:`cosim.coupling_error`)
OPTIONAL_FLUID_OUTPUTS = tuple(FLUID_OUTPUTS_READ)
#: connection targets and the sources each may take
CONNECTION_TARGETS = {
    "structure.force": ("fluid.wall_pressure",),
    "fluid.wall_displacement": ("structure.displacement",),
    "fluid.wall_velocity": ("structure.velocity",),
}

REGION = Section(
    {
        "x_start": Scalar(float, REQUIRED, "left end of the region", unit="m"),
        "x_end": Scalar(float, REQUIRED, "right end of the region", unit="m"),
        "rho": Scalar(float, REQUIRED, "density", low=0.0, low_open=True, unit="kg/m3"),
        "u": Scalar(float, 0.0, "velocity along +x", unit="m/s"),
        "p": Scalar(float, REQUIRED, "pressure", low=0.0, low_open=True, unit="Pa"),
    },
    doc="a piecewise-constant gas state",
)

END = ("piston", "fixed")


def _fluid_fields() -> dict[str, Node]:
    fields: dict[str, Node] = {
        "tube": Section(
            {
                "x_left": Scalar(float, 0.0, "position of the left end", unit="m"),
                "x_right": Scalar(float, REQUIRED, "position of the right end", unit="m"),
            },
            doc="the tube along x",
        ),
        "left": Scalar(str, REQUIRED, "left end: the piston (moved by the structure) or a fixed wall", choices=END),
        "right": Scalar(str, REQUIRED, "right end: the piston or a fixed wall", choices=END),
        "regions": ListOf(REGION, REQUIRED, "gas regions from left to right, covering the tube", min_items=1),
        "n_particles": fluid_options.N_PARTICLES,
        "gamma": fluid_options.GAMMA,
        "effects": scene_nodes.named_effects(
            fluid_options.effects_section(),
            example="{artificial_viscosity: {}, mirror_particles: {}, variable_smoothing_length: {}} (the fluid "
            "package's measured set)",
            doc="fluid effects to compute (fluid.EFFECTS), each with its parameters; one not named is not computed",
        ),
    }
    fields.update(fluid_options.OPTIONS)
    fields.update(
        dimension=planar_options.DIMENSION,
        channel_rows=planar_options.CHANNEL_ROWS,
        channel_height=planar_options.CHANNEL_HEIGHT,
        obstacles=planar_options.OBSTACLES,
        obstacle_repulsion=planar_options.OBSTACLE_REPULSION,
    )
    return fields


def _check_fluid(fluid: dict[str, Any], path: str, problems: Problems) -> None:
    tube = fluid["tube"]
    x_left, x_right = tube["x_left"], tube["x_right"]
    if not x_right > x_left:
        problems.add(f"{path}.tube.x_right", f"{x_right!r} must be > tube.x_left = {x_left!r}")
        return
    tol = 1e-12 * (x_right - x_left)
    edge = x_left
    for i, region in enumerate(fluid["regions"]):
        where = f"{path}.regions[{i}]"
        if abs(region["x_start"] - edge) > tol:
            what = "a gap" if region["x_start"] > edge else "an overlap"
            problems.add(
                f"{where}.x_start",
                f"{region['x_start']!r} leaves {what}; allowed: {edge!r} "
                f"(the end of the previous region or tube.x_left)",
            )
        if not region["x_end"] > region["x_start"]:
            problems.add(f"{where}.x_end", f"{region['x_end']!r} must be > x_start = {region['x_start']!r}")
        edge = region["x_end"]
    if abs(edge - x_right) > tol:
        problems.add(
            f"{path}.regions[{len(fluid['regions']) - 1}].x_end",
            f"{edge!r} does not reach the tube end; allowed: tube.x_right = {x_right!r}",
        )
    if fluid["left"] == "piston" and fluid["right"] == "piston":
        problems.add(f"{path}.right", "'piston' at both ends; allowed: one piston (the other end 'fixed')")
    if fluid["dimension"] == 2:
        planar_options.check_planar(fluid, path, problems)
        planar_options.check_channel(fluid, path, problems)
    else:
        planar_options.check_line(fluid, path, problems)
    gas_rules.check_gas(fluid, path, problems)


FLUID = Section(_fluid_fields(), doc="the gas in the tube (SPH, paper sections 2-3)", post=_check_fluid)

PISTON = Section(
    {
        "area": Scalar(
            float,
            REQUIRED,
            "piston area A: force = -A (p - p_ambient) (the connections must agree)",
            low=0.0,
            low_open=True,
            unit="m2",
        ),
        "ambient_pressure": Scalar(float, REQUIRED, "pressure behind the piston", low=0.0, unit="Pa"),
    },
    default=ABSENT,
    doc="the piston face between the gas and the structure",
)

STRUCTURE = Section(
    {
        "fmu": Scalar(
            str,
            BUILTIN_STRUCTURE,
            "'builtin' (the project's HHT-alpha FMU), the name of another FMU the "
            "project builds ('c_structure': built by cosim build-fmus into the build "
            "folder, used like a foreign FMU) or the path of an FMU file (*.fmu; "
            "relative paths are relative to the scenario file)",
        ),
        "variables": Section(
            {
                role: Scalar(
                    str,
                    ABSENT,
                    f"the FMU's variable for the role '{role}'",
                    nullable=(role == "acceleration"),
                    nonempty=True,
                )
                for role in STRUCTURE_ROLES
            },
            default={},
            doc="role -> the FMU's variable name (defaults: the builtin FMU's names)",
        ),
        "effects": scene_nodes.structure_effects_section(),
        "parameters": MapOf(
            ParameterValue(),
            default={},
            doc="other parameters under the FMU's own names, e.g. mass, alpha: each a finite number, an "
            "integer, true or false or a string (null: not set, the FMU's start value applies)",
        ),
        "parameter_names": scene_nodes.PARAMETER_NAMES,
        "input_hold": Scalar(
            str,
            ABSENT,
            "how the FMU sees its force over a step: 'linear' from the previous to the "
            "new value (the builtin FMU ramps it itself; for another FMU the master ramps "
            "it where the FMU declares input interpolation: FMI 2.0 canInterpolateInputs, "
            "FMI 3.0 intermediate update; default there), 'constant' (held, the FMI "
            "default; default for other FMUs)",
            choices=("linear", "constant"),
        ),
        "energies": Section(
            {
                term: Scalar(str, ABSENT, f"the FMU's output of the structure's {what} [J]", nonempty=True)
                for term, what in STRUCTURE_ENERGY_TERMS.items()
            },
            default={},
            doc="the FMU's outputs of the structure's energies, for the energy balance "
            "(defaults: the builtin FMU's kinetic_energy, strain_energy, damping_work); "
            "a term not mapped is computed from the mass, stiffness and damping "
            "(structure.parameter_names), or the balance says why it is not available",
        ),
        "orientation": Scalar(
            str,
            ABSENT,
            "the FMU's axis against the tube's x: along_x (its displacement grows "
            "along +x) or against_x (along -x: the default connections flip displacement, "
            "velocity and force); default: the sign of the fluid.wall_displacement "
            "connection's factor when connections are given, else along_x",
            choices=AXES,
        ),
        "rest_position": Scalar(
            float,
            ABSENT,
            "the FMU's displacement output with its spring relaxed and the piston at "
            "its tube end (an FMU that outputs an absolute position, e.g. 0.25): the "
            "default connections put the gas's wall at its tube end there, and the "
            "master's potential energy is k (q - rest_position)^2 / 2; default: "
            "-offset/factor of the fluid.wall_displacement connection when "
            "connections are given, else 0 (the builtin FMU's is 0)",
        ),
        "tolerance": Scalar(
            float,
            None,
            "relative tolerance given to the FMU at setup (toleranceDefined), as FMPy "
            "passes it; default: the FMU's DefaultExperiment tolerance, else none",
            low=0.0,
            low_open=True,
            nullable=True,
        ),
    },
    default=ABSENT,
    doc="the structure FMU behind the piston (paper section 4)",
)

CONNECTION = Section(
    {
        "from": Scalar(str, REQUIRED, "source: side.role"),
        "to": Scalar(str, REQUIRED, "target: side.role", choices=tuple(CONNECTION_TARGETS)),
        "factor": Scalar(float, 1.0, "linear transform: to = factor * from + offset (SSP LinearTransformation)"),
        "offset": Scalar(float, 0.0, "linear transform offset"),
    },
    doc="one interface connection",
)


#: how the fluid FMU moves its wall between two communication points (its parameter ``wall_motion``)
WALL_MOTION_CHOICES = ("hermite", "linear")
WALL_MOTION = Scalar(
    str,
    "hermite",
    "how the fluid moves its wall between the wall states the master sends: "
    "'hermite' (the cubic through both positions and velocities: the velocity is "
    "the derivative of the position, so the gas receives exactly the work F dx) or "
    "'linear' (position and velocity each linear in t: inconsistent, the gas "
    "receives int F v dt)",
    choices=WALL_MOTION_CHOICES,
)


COUPLING = Section(
    {
        "mode": scene_nodes.COUPLING_MODE,
        "strategy": Scalar(
            str,
            "serial_staggered",
            "coupling strategy (registry cosim.strategies.STRATEGIES; "
            f"not used with mode none); {AUTO!r}: chosen by the plan for the "
            "scene's added-mass ratio rho c A H / m",
            choices=tuple(STRATEGIES) + (AUTO,),
        ),
        "step": Scalar(float, REQUIRED, "coupling step H; t_n = start_time + n H", low=0.0, low_open=True, unit="s"),
        "wall_motion": WALL_MOTION,
        "step_control": STEP_CONTROL,
        "guard": Section(
            {
                "max_displacement": Scalar(
                    float,
                    None,
                    "stop when the piston's displacement from its rest position "
                    "(structure.rest_position), along the tube, exceeds this (default: "
                    "the tube length)",
                    low=0.0,
                    low_open=True,
                    nullable=True,
                    unit="m",
                ),
                "max_pressure": Scalar(
                    float,
                    None,
                    "stop when |wall pressure| exceeds this",
                    low=0.0,
                    low_open=True,
                    nullable=True,
                    unit="Pa",
                ),
                "max_force": Scalar(
                    float, None, "stop when |force| exceeds this", low=0.0, low_open=True, nullable=True, unit="N"
                ),
                "max_interface_energy": Scalar(
                    float,
                    0.02,
                    "stop when |interface energy| exceeds this fraction of the "
                    "energy in play: the gas's initial energy plus the gross work "
                    "of the gas on the wall so far (an unstable coupling: "
                    "cosim.guard)",
                    low=0.0,
                    low_open=True,
                    nullable=True,
                ),
                "max_energy_error": Scalar(
                    float,
                    0.05,
                    "stop when the closed system's energy balance error exceeds this "
                    "fraction of the energy in play (checked every "
                    f"{BALANCE_EVERY} steps, when the structure's energies are known, "
                    "reported by its FMU or computed from its mass, stiffness and "
                    "damping: a saturated oscillation; cosim.guard)",
                    low=0.0,
                    low_open=True,
                    nullable=True,
                ),
                "warn_energy_error": Scalar(
                    float,
                    0.05,
                    "at the end of a run the guard let finish, warn (summary, results "
                    "attribute 'warnings') when the energy balance error exceeds this "
                    "fraction of the gross work of the gas on the piston: a result not "
                    "to be trusted (cosim.guard)",
                    low=0.0,
                    low_open=True,
                    nullable=True,
                ),
            },
            default={},
            doc="divergence guard: non-finite values always stop the run",
        ),
    },
    doc="how the two FMUs are coupled; the other keys are the options of the strategy it names",
    chooser="strategy",
    variants={**{name: dict(cls.options) for name, cls in STRATEGIES.items()}, AUTO: dict(AUTO_OPTIONS)},
)

OUTPUT = Section(
    {
        "file": Scalar(str, ABSENT, "results file (HDF5); default results/<scenario file stem>.h5; -o overrides"),
        "snapshot_times": ListOf(
            Scalar(float, REQUIRED, "", low=0.0), [], "times of the fluid snapshots", scalar_ok=True
        ),
        "record_every": Scalar(int, 1, "record the interface every n-th coupling step", low=1),
        "flush_seconds": Scalar(
            float, 2.0, "flush the results file at least this often", low=0.0, low_open=True, unit="s"
        ),
        "fmu_log": ListOf(
            Scalar(str, REQUIRED, ""),
            [],
            "FMU debug logging, written to <results>.fmu.log: 'all', or "
            "the log categories to enable (each FMU gets those it "
            "declares; cosim inspect lists them); [] (default): off, "
            "only the FMUs' warnings and errors are kept for messages",
            scalar_ok=True,
        ),
    },
    default={},
    doc="what is written and where",
)

SCENARIO = Section(
    {
        "name": Scalar(str, ABSENT, "a label for plots and summaries"),
        "description": Scalar(str, "", "free text"),
        "start_time": Scalar(float, 0.0, "start of the run", unit="s"),
        "end_time": Scalar(float, REQUIRED, "end of the run", unit="s"),
        "fluid": FLUID,
        "piston": PISTON,
        "structure": STRUCTURE,
        "connections": ListOf(CONNECTION, ABSENT, "interface connections (default: derived from piston)"),
        "coupling": COUPLING,
        "output": OUTPUT,
    },
    doc="a co-simulation scenario",
)


def project_structure_fmus() -> tuple:
    """Names of the project's other structure FMUs a scenario may name in ``structure.fmu``."""
    return tuple(name for name, spec in SPECS.items() if name not in ("fsi_fluid", "fsi_planar_fluid", "fsi_structure"))


def is_fmu_path(value: str) -> bool:
    """A ``structure.fmu`` value naming a file (``*.fmu`` or with a folder), not an FMU name."""
    return value.lower().endswith(".fmu") or "/" in value or "\\" in value


def piston_end(scenario: Mapping[str, Any]) -> str | None:
    """``'left'``/``'right'`` for the end the structure drives, or ``None`` (rigid tube)."""
    for end in ("left", "right"):
        if scenario["fluid"][end] == "piston":
            return end
    return None


def reference_table() -> str:
    """The scenario reference as a markdown table, generated from the schema (``cosim schema``)."""
    return spec_reference_table(SCENARIO, {"EffectMap": "a mapping: effect name -> its parameters"})
