"""Limits of the time step beyond the CFL condition (26), and when a step means the end.

Used by :meth:`fluid.SPHSolver.advance` once per step, after the first stage's rates; ``failure``
is the solver's message maker (:func:`fluid.failure.failure_message` with its state).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Protocol

from .compiled import nearest_to_wall
from .failure import SIDES, SimulationError

if TYPE_CHECKING:
    from .workspace import Workspace


class FailureMessage(Protocol):
    """The solver's message maker: ``what`` at time ``t`` about particle ``particle``."""

    def __call__(self, what: str, t: float, particle: int, by_energy: bool = False) -> str: ...


#: the names of :func:`fluid.step_kernels.time_step`'s limit codes, for messages
LIMIT_NAMES = ("CFL condition (26)", "force criterion", "energy-step criterion")


def wall_approach_limit(
    ws: Workspace,
    dt: float,
    limiting: int,
    limit: str,
    closing: Sequence[float],
    factor: float,
    t: float,
    failure: FailureMessage,
) -> tuple[float, int, str]:
    """Limit the step so that no wall closes more than ``factor`` (the force criterion's,
    ``FluidConfig.force_step_factor``) of its gap to the nearest particle in one step, and stop
    when a particle is already at or beyond a wall.

    ``closing[side]`` is the fastest the wall moves into the gas over the advance.  The CFL
    condition (26) sees a wall only through the ghosts' velocities at the start of the step; a
    wall that accelerates into the gas within the step (a trial iterate of an implicit coupling,
    a light piston) could otherwise overtake the first particle: measured 2.2 km/s reached within
    one 5 us step, which left particle 0 behind the piston.  Returns ``(dt, limiting, limit)``.
    """
    for side in range(2):
        i, gap, speed = nearest_to_wall(ws.x, ws.v, ws.n_real, ws.wall_x[side], side)
        if gap <= 0.0:
            raise SimulationError(
                failure(f"impermeability lost: a particle is at or beyond the {SIDES[side]} wall", t, i)
            )
        approach = closing[side] - speed
        if approach > 0.0 and factor * gap < dt * approach:
            dt, limiting, limit = factor * gap / approach, i, "wall's approach"
    return dt, limiting, limit


def check_step(
    dt: float,
    smallest: float,
    initial_step: float,
    min_step_fraction: float,
    t: float,
    limiting: int,
    limit: str,
    failure: FailureMessage,
) -> None:
    """Stop on a time step that is not finite and positive, or has collapsed below ``smallest``
    (``min_step_fraction`` of the initial CFL step)."""
    by_energy = limit == LIMIT_NAMES[2]
    if not (dt > 0.0 and math.isfinite(dt)):
        raise SimulationError(failure(f"time step {dt!r}: the state is no longer physical", t, limiting, by_energy))
    if dt < smallest:
        raise SimulationError(
            failure(
                f"time step collapse: dt = {dt:.4g} s by the {limit} is below min_step_fraction "
                f"= {min_step_fraction:g} of the initial CFL step {initial_step:.4g} s",
                t,
                limiting,
                by_energy,
            )
        )
