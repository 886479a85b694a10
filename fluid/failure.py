"""Readable reasons for a :class:`fluid.SimulationError`: which particle, its state, the likely cause.

Only called when an integration has to stop, so it may be slow and plain numpy.  The causes are
the ones measured on the hard cases (docs/measurements/fluid.md, "Robustness"): a particle's internal
energy drained at a strong contact, particles collapsing onto each other or onto a wall that
is driven into the gas, and a state that is no longer finite.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .arrays import FloatArray

if TYPE_CHECKING:
    from .step_limits import FailureMessage
    from .workspace import Workspace

SIDES = ("left", "right")


class SimulationError(RuntimeError):
    """The integration cannot continue: a state that is not physical (not finite, e <= 0), a
    time step collapsing below ``min_step_fraction`` of the initial one, too many sub-steps.
    The message names the time, the particle, its state and the likely cause."""


#: a neighbour or a wall this close, in units of the particle's h, counts as "collapsed onto"
CLOSE = 0.05


def particle_state(ws: Workspace, i: int) -> str:
    """``particle 149 (x = ..., rho = ..., u = ..., p = ..., e = ..., h = ...)``."""
    return (
        f"particle {i} (x = {ws.x[i]:.6g} m, rho = {ws.rho[i]:.4g} kg/m3, u = {ws.v[i]:.4g} m/s, "
        f"p = {ws.p[i]:.4g} Pa, e = {ws.e[i]:.4g} J/kg, h = {ws.h[i]:.4g} m)"
    )


def _nearest_neighbour(ws: Workspace, i: int) -> tuple[int, float]:
    n = ws.n_real
    gaps = np.abs(ws.x[:n] - ws.x[i])
    gaps[i] = math.inf
    j = int(np.argmin(gaps)) if n > 1 else i
    return j, float(gaps[j]) if n > 1 else math.inf


def likely_causes(ws: Workspace, i: int, energy_equation: str, by_energy: bool = False) -> list[str]:
    """The causes the state of particle ``i`` points to, most specific first."""
    causes = []
    values = (ws.x[i], ws.v[i], ws.e[i], ws.rho[i], ws.h[i])
    if not all(math.isfinite(float(v)) for v in values):
        causes.append(
            "its state is not finite (an earlier step overflowed: look for a wall driven "
            "into the gas without bound, e.g. an unstable coupling)"
        )
        return causes
    h = float(ws.h[i])
    if ws.e[i] <= 0.0 or by_energy:
        cause = (
            "its internal energy is drained faster than the step can follow (e -> 0): it "
            "expands against a neighbour of much higher pressure"
        )
        if energy_equation == "eq22":
            cause += (
                "; the energy equation 'eq22' (the paper's) gives a cold particle half of "
                "its hot neighbour's expansion work at a strong contact; "
                "energy_equation='compatible' does not"
            )
        causes.append(cause)
    j, gap = _nearest_neighbour(ws, i)
    if gap < CLOSE * h:
        causes.append(
            f"it has collapsed onto particle {j} (distance {gap:.3g} m = {gap / h:.2g} h): "
            "a compression the particle resolution cannot carry"
        )
    for side in range(2):
        if not ws.wall_active[side]:
            continue
        inside = ws.x[i] - ws.wall_x[side] if side == 0 else ws.wall_x[side] - ws.x[i]
        if inside < CLOSE * h:
            where = "behind" if inside <= 0.0 else "pressed against"
            causes.append(
                f"it is {where} the {SIDES[side]} wall (at x = {ws.wall_x[side]:.6g} m, "
                f"moving at {ws.wall_v[side]:.4g} m/s; gap {inside:.3g} m): the wall is "
                "driven into the gas faster than the gas can respond"
            )
    signal = max(float(ws.signal[i]), float(ws.force_signal[i]))
    if not causes and signal > 3.0 * max(float(ws.c[i]), 1e-300):
        causes.append(
            f"its signal speed {signal:.4g} m/s is {signal / max(ws.c[i], 1e-300):.3g} "
            f"times its sound speed: a strong compression (artificial viscosity or "
            "repulsion), e.g. an unstable coupling driving the wall"
        )
    if not causes:
        causes.append(
            f"its sound speed is {ws.c[i]:.4g} m/s over h = {h:.3g} m: the gas is heated or "
            "compressed far beyond its initial state"
        )
    return causes


def failure_message(ws: Workspace, t: float, i: int, what: str, energy_equation: str, by_energy: bool = False) -> str:
    """``what`` at time ``t``, the state of particle ``i`` and its likely causes."""
    if i < 0 or i >= ws.n_real:
        return f"{what} at t = {t!r} s"
    causes = "; ".join(likely_causes(ws, i, energy_equation, by_energy))
    return f"{what} at t = {t!r} s: {particle_state(ws, i)}. Likely cause: {causes}"


#: what a compiled kernel raises on a state that is no longer physical
ARITHMETIC_FAULTS = (ZeroDivisionError, FloatingPointError, OverflowError)


class ParticleDensities(Protocol):
    """The part of a solver's workspace :func:`arithmetic_fault` reads."""

    rho: FloatArray
    n_real: int


def arithmetic_fault(exc: ArithmeticError, ws: ParticleDensities, t: float, failure: FailureMessage) -> SimulationError:
    """The error to raise for an arithmetic fault in a right-hand-side evaluation at time
    ``t``, about the real particle of lowest density."""
    thinnest = int(np.argmin(ws.rho[: ws.n_real]))
    return SimulationError(
        failure(
            f"{type(exc).__name__} ({exc}) in a right-hand-side evaluation: the state is no longer physical",
            t,
            thinnest,
        )
    )
