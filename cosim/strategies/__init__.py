"""Coupling strategies: a registry from name to class (tests parametrise over it).

``implicit`` iterates within the step with save/restore rollback and an interface accelerator
(:mod:`cosim.acceleration`). The master needs no change for new strategies: a strategy only uses
:class:`cosim.coupled.CoupledSystem`, and its options (declared on its class) reach the scenario
schema and ``cosim schema`` by themselves.
"""

from .base import InterfaceDefect, Requirements, Strategy
from .fluid_only import FluidOnly
from .implicit import Implicit
from .parallel import Parallel
from .predictors import PREDICTORS
from .staggered import SerialStaggered, SubCycled

#: strategy name -> class
STRATEGIES = {cls.name: cls for cls in (SerialStaggered, SubCycled, Parallel, Implicit, FluidOnly)}

#: strategies that couple a structure (all but fluid_only)
COUPLED = tuple(name for name in STRATEGIES if name != FluidOnly.name)

__all__ = ["STRATEGIES", "COUPLED", "PREDICTORS", "InterfaceDefect", "Requirements", "Strategy"]
