"""``fsi_planar_fluid``: the planar SPH gas of :mod:`fluid.planar` behind the 1D fluid FMU's wall contract."""

from __future__ import annotations

import json

from ..interface import FmuSpec, Variable
from .common import PYTHON_FMU_CAPABILITIES
from .fluid import FLUID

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
