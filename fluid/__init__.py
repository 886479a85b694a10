"""SPH gas solver of Frunzulică, Dumitrache & Stoia-Djeska (2010), §2–3 (pure numerics)."""

from .config import FluidConfig, GasRegion
from .density import DENSITY_MODELS
from .effects import EFFECTS
from .energy import ENERGY_EQUATIONS
from .failure import SimulationError
from .integrators import INTEGRATORS
from .kernels import KERNELS
from .params import ConfigError, Param, describe_registry
from .solver import SPHSolver
from .wall_pressure import WALL_PRESSURES
from .walls import WallPath

__all__ = [
    "FluidConfig",
    "GasRegion",
    "SPHSolver",
    "WallPath",
    "ConfigError",
    "SimulationError",
    "Param",
    "describe_registry",
    "KERNELS",
    "DENSITY_MODELS",
    "EFFECTS",
    "INTEGRATORS",
    "ENERGY_EQUATIONS",
    "WALL_PRESSURES",
]
