"""The registries a scene is made of: the structure's effects and the coupling modes.

A scene names its physics explicitly: the fluid's effects (``fluid.EFFECTS``), the structure's
effects (:data:`STRUCTURE_EFFECTS`: spring, damping) and the coupling mode
(:data:`COUPLING_MODES`: two-way, one-way, none).  Whatever it does not name is not computed,
not loaded and not paid for.  The scenario schema lists these registries; a resolved scenario
holds the scene's choices as typed values (:mod:`cosim.scenario.setup`).
"""

from .coupling_modes import COUPLING_MODES, CouplingMode, OneWaySystem
from .structure_effects import PARAMETER_ROLES, STRUCTURE_EFFECTS, StructureEffect

__all__ = ["COUPLING_MODES", "CouplingMode", "OneWaySystem", "PARAMETER_ROLES", "STRUCTURE_EFFECTS", "StructureEffect"]
