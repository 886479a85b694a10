"""The project FMUs' interfaces and capability flags (one table each; see :mod:`fmus.interface`).

``STRUCTURE``   — ``fsi_structure``: the HHT-α structure of :mod:`structure` (paper §4, eq. 28).
``FLUID``       — ``fsi_fluid``: the SPH gas of :mod:`fluid` (paper §2–3, eqs. 10–27).
``PLANAR_FLUID`` — ``fsi_planar_fluid``: the planar SPH gas of :mod:`fluid.planar` with one moving
                  wall, the piston, and the 1D fluid FMU's wall contract: the same inputs and the
                  same outputs per unit piston area (the gas's sums per unit depth divided by the
                  piston's face length), so a master that couples ``fsi_fluid`` through the piston
                  area A couples it with A = face length x depth; it adds ``wall_force``, the
                  pressure integrated over the piston's face per unit depth, and ``face_length``.
``C_STRUCTURE`` — ``c_structure``: a spring–mass–damper written in C against the FMI 2.0 headers,
                  standing in for an FMU exported by another tool (its own names, no state saving,
                  classical RK4, input interpolation, some variables without units).
``C_STRUCTURE3`` — ``c_structure3``: the same C model built against the FMI 3.0 headers.
"""

from __future__ import annotations

import dataclasses
import json

from .interface import FmuSpec, Variable

ALPHA_MIN = -1.0 / 3.0

#: Flags shared by the pythonfmu FMUs. ``needsExecutionTool``: they run inside a Python that has
#: this project installed.  ``canInterpolateInputs`` is false because pythonfmu 0.7 answers
#: fmi2SetRealInputDerivatives with fmi2Error ("FMI function not supported").
PYTHON_FMU_CAPABILITIES = {
    "needsExecutionTool": True,
    "canHandleVariableCommunicationStepSize": True,
    "canInterpolateInputs": False,
    "maxOutputDerivativeOrder": 0,
    "canRunAsynchronuously": False,
    "canBeInstantiatedOnlyOncePerProcess": False,
    "canNotUseMemoryManagementFunctions": True,
    "canGetAndSetFMUstate": True,
    "canSerializeFMUstate": False,
    "providesDirectionalDerivative": False,
}

#: The fluid FMU's default ``config``: the seed paper's shock tube (§5) in a 1 m tube, membrane at
#: 0.5 m, the piston (moving wall) on the low-pressure side at x = 0.
SEED_FLUID_CONFIG = json.dumps(
    {
        "regions": [
            {"x_start": 0.0, "x_end": 0.5, "rho": 1.0, "u": 0.0, "p": 1.0e5},
            {"x_start": 0.5, "x_end": 1.0, "rho": 10.0, "u": 0.0, "p": 1.0e6},
        ],
        "n_particles": 500,
        "gamma": 1.4,
        "left_wall": "moving",
        "right_wall": "fixed",
    },
    sort_keys=True,
)

_STRUCTURE_MODEL = ("mass", "damping", "stiffness", "stiffness_cubic")

STRUCTURE = FmuSpec(
    name="fsi_structure",
    description=(
        "Single-degree-of-freedom structure m q'' + c q' + k q + k3 q^3 = F (paper eq. 28) "
        "integrated by HHT-alpha; the force is linear in time over a communication step "
        "(force_interpolation='linear') or held (='hold')."
    ),
    variables=(
        Variable(
            "force",
            "input",
            "continuous",
            start=0.0,
            unit="N",
            description="Generalised force Q on the structure at the end of the coming step",
        ),
        Variable(
            "displacement",
            "output",
            "continuous",
            unit="m",
            description="Generalised coordinate q",
            initial_dependencies=("x0",),
        ),
        Variable("velocity", "output", "continuous", unit="m/s", description="dq/dt", initial_dependencies=("v0",)),
        Variable(
            "acceleration",
            "output",
            "continuous",
            unit="m/s2",
            description="d2q/dt2 (at t0 from equilibrium with the initial force)",
            initial_dependencies=("force",) + _STRUCTURE_MODEL + ("x0", "v0"),
        ),
        Variable(
            "kinetic_energy",
            "output",
            "continuous",
            unit="J",
            description="m v^2 / 2",
            initial_dependencies=("mass", "v0"),
        ),
        Variable(
            "strain_energy",
            "output",
            "continuous",
            unit="J",
            description="k q^2 / 2 + k3 q^4 / 4",
            initial_dependencies=("stiffness", "stiffness_cubic", "x0"),
        ),
        Variable(
            "damping_work",
            "output",
            "continuous",
            unit="J",
            description="Energy dissipated by the damper since the start time",
        ),
        Variable(
            "mass", "parameter", "fixed", start=0.5, unit="kg", minimum=0.0, exclusive_minimum=True, description="m"
        ),
        Variable("damping", "parameter", "fixed", start=0.01, unit="kg/s", minimum=0.0, description="c"),
        Variable("stiffness", "parameter", "fixed", start=1.0e5, unit="N/m", minimum=0.0, description="k"),
        Variable(
            "stiffness_cubic",
            "parameter",
            "fixed",
            start=0.0,
            unit="N/m3",
            description="k3 of the spring force k q + k3 q^3 (> 0 hardens, < 0 softens)",
        ),
        Variable(
            "alpha",
            "parameter",
            "fixed",
            start=-0.05,
            unit="1",
            minimum=ALPHA_MIN,
            maximum=0.0,
            description="HHT-alpha parameter",
        ),
        Variable("x0", "parameter", "fixed", start=0.0, unit="m", description="q at the start time"),
        Variable("v0", "parameter", "fixed", start=0.0, unit="m/s", description="dq/dt at the start time"),
        Variable(
            "max_step",
            "parameter",
            "fixed",
            start=1.0e-5,
            unit="s",
            minimum=0.0,
            exclusive_minimum=True,
            description="Largest internal HHT step; a communication step is cut into equal sub-steps",
        ),
        Variable(
            "newton_tol",
            "parameter",
            "fixed",
            start=1.0e-10,
            unit="1",
            minimum=0.0,
            exclusive_minimum=True,
            description="Relative Newton tolerance (nonlinear spring)",
        ),
        Variable(
            "newton_max_iter",
            "parameter",
            "fixed",
            type="Integer",
            start=25,
            minimum=1,
            description="Newton iteration limit per HHT step",
        ),
        Variable(
            "force_interpolation",
            "parameter",
            "fixed",
            type="String",
            start="linear",
            choices=("linear", "hold"),
            description=(
                "'linear': the load goes linearly from the force of the previous "
                "communication point to the force set before this doStep; 'hold': "
                "the force set before doStep acts over the whole step"
            ),
        ),
    ),
    capabilities=PYTHON_FMU_CAPABILITIES,
)

FLUID = FmuSpec(
    name="fsi_fluid",
    description=(
        "1D SPH gas in a tube (paper eqs. 10-27) with a moving left wall; sub-cycles with its own "
        "CFL steps inside doStep; the wall moves linearly between the inputs at the previous and "
        "the current communication point."
    ),
    variables=(
        Variable(
            "wall_displacement",
            "input",
            "continuous",
            start=0.0,
            unit="m",
            description="Wall displacement q from its initial position, at the end of the coming step",
        ),
        Variable(
            "wall_velocity",
            "input",
            "continuous",
            start=0.0,
            unit="m/s",
            description="Wall velocity dq/dt at the end of the coming step",
        ),
        Variable(
            "wall_pressure",
            "output",
            "continuous",
            unit="Pa",
            description="Gas pressure extrapolated to the moving wall",
            initial_dependencies=("config",),
        ),
        Variable(
            "mean_wall_pressure",
            "output",
            "continuous",
            unit="Pa",
            description=(
                "Mean of wall_pressure over the last doStep (the impulse per unit area the gas gave "
                "the moving wall over its sub-steps, over the step); wall_pressure before the first "
                "step and when no wall moves"
            ),
            initial_dependencies=("config",),
        ),
        Variable(
            "wall_density",
            "output",
            "continuous",
            unit="kg/m3",
            description="Gas density extrapolated to the moving wall (limited linear MLS fit)",
            initial_dependencies=("config",),
        ),
        Variable(
            "total_energy",
            "output",
            "continuous",
            unit="J/m2",
            description="Kinetic plus internal energy of the gas per unit cross-section",
            initial_dependencies=("config",),
        ),
        Variable(
            "mass",
            "output",
            "continuous",
            unit="kg/m2",
            description="Gas mass per unit cross-section",
            initial_dependencies=("config",),
        ),
        Variable(
            "momentum",
            "output",
            "continuous",
            unit="kg/(m.s)",
            description="Gas momentum per unit cross-section",
            initial_dependencies=("config",),
        ),
        Variable(
            "min_density",
            "output",
            "continuous",
            unit="kg/m3",
            description="Smallest particle density",
            initial_dependencies=("config",),
        ),
        Variable(
            "min_pressure",
            "output",
            "continuous",
            unit="Pa",
            description="Smallest particle pressure",
            initial_dependencies=("config",),
        ),
        Variable(
            "min_energy",
            "output",
            "continuous",
            unit="J/kg",
            description="Smallest particle specific internal energy",
            initial_dependencies=("config",),
        ),
        Variable(
            "steps", "output", "discrete", type="Integer", description="SPH time steps taken since the start time"
        ),
        # Real, so that masters record it with the other diagnostics (they record Real outputs)
        Variable(
            "particles_outside",
            "output",
            "discrete",
            unit="1",
            description="Number of gas particles at or beyond a wall or the piston (0: impermeable)",
            initial_dependencies=("config",),
        ),
        Variable(
            "max_penetration",
            "output",
            "continuous",
            unit="m",
            description="Largest depth of a gas particle beyond a wall or the piston (0 when none)",
            initial_dependencies=("config",),
        ),
        Variable(
            "wall_work",
            "output",
            "continuous",
            unit="J/m2",
            description="Work done by the moving wall on the gas since the start time",
        ),
        Variable(
            "component_costs",
            "output",
            "discrete",
            type="String",
            description=(
                "JSON {evaluations: {component: calls}, seconds: {component: wall "
                "time}} of the SPH solver's components (core terms and effects) "
                "since the start time, including work later rolled back"
            ),
        ),
        Variable(
            "config",
            "parameter",
            "fixed",
            type="String",
            start=SEED_FLUID_CONFIG,
            description=(
                "JSON object for fluid.FluidConfig.from_mapping; at most one wall "
                "'moving' (the one the wall inputs drive)"
            ),
        ),
        Variable(
            "wall_motion",
            "parameter",
            "fixed",
            type="String",
            start="linear",
            choices=("linear", "hermite"),
            description=(
                "'linear': wall position and velocity each linear in t between the "
                "inputs at the previous and the current communication point; "
                "'hermite': the cubic through both positions and velocities"
            ),
        ),
        Variable(
            "snapshot_times",
            "parameter",
            "fixed",
            type="String",
            start="",
            description="Times [s] of field snapshots, separated by commas or spaces ('' = none)",
        ),
        Variable(
            "snapshot_file",
            "parameter",
            "fixed",
            type="String",
            start="",
            description="HDF5 file for the snapshots ('' = write none)",
        ),
    ),
    capabilities=PYTHON_FMU_CAPABILITIES,
)

C_STRUCTURE = FmuSpec(
    name="c_structure",
    description=(
        "Spring-mass-damper m s'' + d s' + k s + k3 s^3 = F written in C against the FMI 2.0 "
        "headers; classical RK4 on equal internal sub-steps no longer than h_max; the input F is "
        "held over a communication step, or ramped with the derivative set by "
        "fmi2SetRealInputDerivatives"
    ),
    variables=(
        Variable("F", "input", "continuous", start=0.0, description="force"),
        Variable("s", "output", "continuous", unit="m", description="position", initial_dependencies=("s0",)),
        Variable("v", "output", "continuous", unit="m/s", description="velocity", initial_dependencies=("v0",)),
        Variable(
            "a",
            "output",
            "continuous",
            description="acceleration",
            initial_dependencies=("F", "m", "d", "k", "k3", "s0", "v0"),
        ),
        Variable(
            "m", "parameter", "fixed", start=0.5, unit="kg", minimum=0.0, exclusive_minimum=True, description="mass"
        ),
        Variable("d", "parameter", "fixed", start=0.01, description="damping coefficient", minimum=0.0),
        Variable("k", "parameter", "fixed", start=1.0e5, description="spring stiffness", minimum=0.0),
        Variable("k3", "parameter", "fixed", start=0.0, description="cubic spring stiffness"),
        Variable("s0", "parameter", "fixed", start=0.0, unit="m", description="initial position"),
        Variable("v0", "parameter", "fixed", start=0.0, unit="m/s", description="initial velocity"),
        Variable(
            "h_max",
            "parameter",
            "fixed",
            start=1.0e-5,
            unit="s",
            minimum=0.0,
            exclusive_minimum=True,
            description="largest internal RK4 step",
        ),
    ),
    capabilities={
        "needsExecutionTool": False,
        "canHandleVariableCommunicationStepSize": True,
        "canInterpolateInputs": True,
        "maxOutputDerivativeOrder": 1,
        "canRunAsynchronuously": False,
        "canBeInstantiatedOnlyOncePerProcess": False,
        "canNotUseMemoryManagementFunctions": True,
        "canGetAndSetFMUstate": False,
        "canSerializeFMUstate": False,
        "providesDirectionalDerivative": False,
    },
)

#: the same model built against the FMI 3.0 headers: its description says providesIntermediateUpdate
#: and intermediateUpdate on F where the FMI 2.0 one says canInterpolateInputs (fmus.model_description3)
C_STRUCTURE3 = dataclasses.replace(
    C_STRUCTURE,
    name="c_structure3",
    fmi_version="3.0",
    description=(
        "Spring-mass-damper m s'' + d s' + k s + k3 s^3 = F written in C against the FMI 3.0 "
        "headers; classical RK4 on equal internal sub-steps no longer than h_max; the input F is "
        "held over a communication step, or set by the importer at each intermediate update"
    ),
)

#: The default ``config``: the seed paper's shock tube (§5) as a straight channel 1 m long and
#: 0.1 m high, periodic across, membrane at 0.5 m, the piston at x = 0 (5 mm spacing).
SEED_PLANAR_CONFIG = json.dumps(
    {
        "blocks": [
            {"x_start": 0.0, "x_end": 0.5, "y_start": 0.0, "y_end": 0.1, "rho": 1.0, "p": 1.0e5},
            {"x_start": 0.5, "x_end": 1.0, "y_start": 0.0, "y_end": 0.1, "rho": 10.0, "p": 1.0e6},
        ],
        "spacing": 0.005,
        "walls": [
            {"name": "piston", "point": [0.0, 0.0], "normal": [1.0, 0.0], "motion": "moving"},
            {"name": "end", "point": [1.0, 0.0], "normal": [-1.0, 0.0]},
        ],
        "periodic": {"y": [0.0, 0.1]},
        "gamma": 1.4,
    },
    sort_keys=True,
)

_SHARED = {v.name: v for v in FLUID.variables}
_PER_AREA = "per unit piston area (per unit depth over the face length)"

PLANAR_FLUID = FmuSpec(
    name="fsi_planar_fluid",
    description=(
        "2D SPH gas (paper eqs. 10-27 in the plane) with a moving wall, the piston; sub-cycles "
        "with its own CFL steps inside doStep; the piston moves along its normal between the "
        "inputs at the previous and the current communication point."
    ),
    variables=(
        Variable(
            "wall_displacement",
            "input",
            "continuous",
            start=0.0,
            unit="m",
            description=(
                "Piston displacement q along its normal into the gas from its "
                "configured position, at the end of the coming step"
            ),
        ),
        Variable(
            "wall_velocity",
            "input",
            "continuous",
            start=0.0,
            unit="m/s",
            description="Piston velocity dq/dt at the end of the coming step",
        ),
        Variable(
            "wall_pressure",
            "output",
            "continuous",
            unit="Pa",
            description="Mean gas pressure on the piston: wall_force over face_length",
            initial_dependencies=("config",),
        ),
        Variable(
            "wall_force",
            "output",
            "continuous",
            unit="N/m",
            description=(
                "Gas pressure integrated over the piston's face, per unit depth (pushing the piston out of the gas)"
            ),
            initial_dependencies=("config",),
        ),
        Variable(
            "face_length",
            "output",
            "continuous",
            unit="m",
            description="Length of the piston's face in contact with the gas",
            initial_dependencies=("config",),
        ),
        Variable(
            "total_energy",
            "output",
            "continuous",
            unit="J/m2",
            description=f"Kinetic plus internal energy of the gas {_PER_AREA}",
            initial_dependencies=("config",),
        ),
        Variable(
            "mass",
            "output",
            "continuous",
            unit="kg/m2",
            description=f"Gas mass {_PER_AREA}",
            initial_dependencies=("config",),
        ),
        Variable(
            "momentum",
            "output",
            "continuous",
            unit="kg/(m.s)",
            description=f"Gas momentum along the piston's normal {_PER_AREA}",
            initial_dependencies=("config",),
        ),
        _SHARED["min_density"],
        _SHARED["min_pressure"],
        _SHARED["min_energy"],
        _SHARED["steps"],
        _SHARED["particles_outside"],
        _SHARED["max_penetration"],
        Variable(
            "wall_work",
            "output",
            "continuous",
            unit="J/m2",
            description=f"Work done by the piston on the gas since the start time {_PER_AREA}",
        ),
        _SHARED["component_costs"],
        Variable(
            "config",
            "parameter",
            "fixed",
            type="String",
            start=SEED_PLANAR_CONFIG,
            description=(
                "JSON object for fluid.planar.PlanarConfig.from_mapping with exactly "
                "one wall 'moving' (the piston the wall inputs drive)"
            ),
        ),
        _SHARED["wall_motion"],
        _SHARED["snapshot_times"],
        _SHARED["snapshot_file"],
    ),
    capabilities=PYTHON_FMU_CAPABILITIES,
)

SPECS = {spec.name: spec for spec in (STRUCTURE, FLUID, PLANAR_FLUID, C_STRUCTURE, C_STRUCTURE3)}
