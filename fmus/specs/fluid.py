"""``fsi_fluid``: the SPH gas of :mod:`fluid` (paper §2–3, eqs. 10–27), and its default configuration."""

from __future__ import annotations

import json

from ..interface import FmuSpec, Variable
from .common import PYTHON_FMU_CAPABILITIES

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
