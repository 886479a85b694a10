"""Explicit staggered strategies: serial (Gauss–Seidel) and sub-cycled.

Conventional serial staggered procedure (CSS), Piperno, Farhat & Larrouturou (1995), Piperno &
Farhat (2001); it is the time-staggered algorithm of the seed paper's Fig. 4 coupling eq. (28)
to the gas. One coupling step ``[t_n, t_{n+1}]``:

1. predict the wall motion ``(q^P, v^P)`` at the end of the step from the structure at ``t_n``
   (:mod:`cosim.strategies.predictors`);
2. advance the fluid to ``t_{n+1}`` with the wall moving to ``(q^P, v^P)``;
3. transfer the wall pressure ``p_{n+1}`` as the force ``F_{n+1} = factor p_{n+1} + offset``;
4. advance the structure to ``t_{n+1}`` with that force.

The sub-cycled variant (Piperno & Farhat 2001, section on sub-cycling) lets each side take its
own number of equal sub-steps inside ``H``: the fluid takes ``fluid_substeps`` communication
steps with the wall motion read from the predictor at each sub-step end (the fluid FMU itself
takes its CFL steps inside each), then the structure takes ``structure_substeps`` steps with
the force interpolated linearly in time between the fluid's pressure samples — interface data
interpolated over the step, not held. With one sub-step each it is CSS.
"""

from __future__ import annotations

from typing import Any

from ..coupled import CoupledSystem
from ..spec import Scalar
from .base import PREDICTOR, InterfaceDefect, Strategy
from .predictors import PREDICTORS


class SerialStaggered(Strategy):
    """Gauss–Seidel: structure predicted, fluid advanced, structure corrected (CSS)."""

    name = "serial_staggered"
    summary = "explicit serial staggered (Gauss-Seidel, CSS of Piperno & Farhat) with a structural predictor"
    options = {"predictor": PREDICTOR}

    def start(self, system: CoupledSystem) -> None:
        self._predict = PREDICTORS[self.predictor]

    def step(self, system: CoupledSystem, n: int) -> dict[str, Any] | None:
        H = system.H
        q, v = self._predict(system, H)
        t0, h = system.time(n), system.step(n)
        system.advance_structure(t0, h, system.force(system.advance_fluid(t0, h, q, v)))
        return None


class SubCycled(Strategy):
    """Each side takes its own equal sub-steps inside H; interface data interpolated over the step."""

    name = "subcycled"
    summary = "explicit staggered with fluid and structure sub-cycling, interface data interpolated"
    options = {
        "predictor": PREDICTOR,
        "fluid_substeps": Scalar(int, 1, "fluid communication steps per coupling step", low=1),
        "structure_substeps": Scalar(int, 1, "structure steps per coupling step", low=1),
    }

    def start(self, system: CoupledSystem) -> None:
        self._predict = PREDICTORS[self.predictor]
        self._chord_bias = chord_bias(self.fluid_substeps, self.structure_substeps)
        self._wall_chord_bias = chord_bias(self.fluid_substeps, self.fluid_substeps)

    def step(self, system: CoupledSystem, n: int) -> dict[str, Any] | None:
        t_n, H = system.time(n), system.H
        samples_t, samples_p = [0.0], [system.p]
        grid = system.grid
        for t0, h in grid.sub_steps(n, self.fluid_substeps):
            tau = t0 + h - t_n
            q, v = self._predict(system, tau)
            samples_p.append(system.advance_fluid(t0, h, q, v))
            samples_t.append(tau)
        samples_t[-1] = H
        for t0, h in grid.sub_steps(n, self.structure_substeps):
            p = _interpolate(samples_t, samples_p, t0 + h - t_n)
            system.advance_structure(t0, h, system.force(p))
        return None

    def interface_defect(self, system: CoupledSystem) -> InterfaceDefect | None:
        """The explicit defect; the structure's force ramps between its sub-steps' ends,
        interpolated between the fluid's sub-step samples, and the fluid's wall between its
        sub-steps' ends (:func:`chord_bias`)."""
        defect = super().interface_defect(system)
        return InterfaceDefect(defect.velocity, defect.force, self._chord_bias, self._wall_chord_bias)


def chord_bias(fluid_substeps: int, structure_substeps: int, points: int = 4096) -> float:
    """The mean over a step of the force the structure gets minus ``f(t) = t^2 / 2`` on
    ``[0, 1]``: the force sampled at the fluid's sub-step ends, interpolated linearly at the
    structure's, ramped linearly over each structure sub-step (the midpoint rule on ``points``
    cells; 1/12 with one sub-step each)."""
    fluid_t = [k / fluid_substeps for k in range(fluid_substeps + 1)]
    fluid_f = [0.5 * t * t for t in fluid_t]
    nodes_t = [j / structure_substeps for j in range(structure_substeps + 1)]
    nodes_f = [_interpolate(fluid_t, fluid_f, t) for t in nodes_t]
    total = 0.0
    for i in range(points):
        t = (i + 0.5) / points
        total += _interpolate(nodes_t, nodes_f, t) - 0.5 * t * t
    return total / points


def _interpolate(ts, ys, t):
    """Piecewise-linear interpolation on increasing ``ts`` (ends included)."""
    for k in range(1, len(ts)):
        if t <= ts[k] or k == len(ts) - 1:
            w = (t - ts[k - 1]) / (ts[k] - ts[k - 1])
            return ys[k - 1] + w * (ys[k] - ys[k - 1])
    return ys[-1]
