"""No coupling: a rigid tube, the fluid FMU alone (no structure FMU is loaded at all)."""

from __future__ import annotations

from typing import Any

from ..coupled import CoupledSystem
from .base import InterfaceDefect, Strategy


class FluidOnly(Strategy):
    """Advance the fluid by H with fixed walls; the default when no tube end is a piston."""

    name = "fluid_only"
    summary = "rigid walls: only the fluid FMU runs"
    options = {}

    def step(self, system: CoupledSystem, n: int) -> dict[str, Any] | None:
        system.advance_fluid(system.time(n), system.step(n), 0.0, 0.0)
        return None

    def interface_defect(self, system: CoupledSystem) -> InterfaceDefect | None:
        """None: rigid walls, nothing is coupled."""
        return None
