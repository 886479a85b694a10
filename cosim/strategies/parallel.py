"""Explicit parallel (Jacobi) coupling.

Both sides advance over ``[t_n, t_{n+1}]`` from data at ``t_n`` only, so in a distributed setting
they could run at the same time (Piperno & Farhat 2001, the conventional parallel procedure; FMI
masters call it Jacobi): the fluid with the predicted wall motion, the structure with the force
held at ``F_n``. The structure does not see the pressure of the step it takes: one order less
accurate in the force than the serial procedure, which the interface energy shows.
"""

from __future__ import annotations

from typing import Any

from ..coupled import CoupledSystem
from .base import PREDICTOR, Strategy
from .predictors import PREDICTORS


class Parallel(Strategy):
    """Jacobi: fluid and structure both from t_n data; the force is held over the step."""

    name = "parallel"
    summary = "explicit parallel (Jacobi): both sides from t_n data, force held over the step"
    options = {"predictor": PREDICTOR}

    def start(self, system: CoupledSystem) -> None:
        self._predict = PREDICTORS[self.predictor]

    def step(self, system: CoupledSystem, n: int) -> dict[str, Any] | None:
        t0, h = system.time(n), system.step(n)
        force_n = system.force(system.p)
        q, v = self._predict(system, system.H)
        system.advance_fluid(t0, h, q, v)
        system.advance_structure(t0, h, force_n)
        return None
