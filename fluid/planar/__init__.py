"""The seed paper's SPH gas dynamics (§2–3) in two dimensions (pure numerics).

A gas in the plane between straight walls (whole lines fixed or moving along their normal, or
fixed finite segments: the faces of obstacles; mirror ghosts and the repulsive force (27))
and/or periodic, with free boundaries elsewhere; the kernels, density, energy equations,
integrators and parameters of :mod:`fluid`.
"""

from .config import GasBlock, PlanarConfig, PlanarWall
from .effects import PLANAR_EFFECTS
from .geometry import obstacle_walls
from .solver import PlanarSolver
from .wall_load import PLANAR_WALL_PRESSURES

__all__ = [
    "GasBlock",
    "PlanarConfig",
    "PlanarWall",
    "PlanarSolver",
    "PLANAR_EFFECTS",
    "PLANAR_WALL_PRESSURES",
    "obstacle_walls",
]
