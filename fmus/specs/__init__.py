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

from .c_structure import C_STRUCTURE, C_STRUCTURE3
from .common import ALPHA_MIN, PYTHON_FMU_CAPABILITIES
from .fluid import FLUID, SEED_FLUID_CONFIG
from .planar import PLANAR_FLUID, SEED_PLANAR_CONFIG
from .structure import STRUCTURE

SPECS = {spec.name: spec for spec in (STRUCTURE, FLUID, PLANAR_FLUID, C_STRUCTURE, C_STRUCTURE3)}

__all__ = [
    "ALPHA_MIN",
    "C_STRUCTURE",
    "C_STRUCTURE3",
    "FLUID",
    "PLANAR_FLUID",
    "PYTHON_FMU_CAPABILITIES",
    "SEED_FLUID_CONFIG",
    "SEED_PLANAR_CONFIG",
    "SPECS",
    "STRUCTURE",
]
