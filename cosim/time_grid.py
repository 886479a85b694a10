"""Communication points: every doStep starts where the FMU is, the last one ends at the stop time.

FMI defines ``tc_{i+1} = tc_i + hc_i`` (FMI 2.0 §4.2.2, FMI 3.0 §4.2.1), and an FMU computes its
own time as ``currentCommunicationPoint + communicationStepSize`` in floating point. An FMU may
refuse a ``doStep`` that does not start at that time, and one that ends past the ``stopTime``
given at setup by a single ulp (FMI 2.0 allows ``fmi2Error`` there). ``t_start + n H`` does not
help by itself: ``2999 * 1e-5 + 1e-5`` is ``0.030000000000000002``, past a stop time of 0.03.

So the master's grid is, as FMPy's is, the ticks ``t_n = t_start + n H`` (never accumulated) with
the last tick the stop time itself, ``t_N = t_end``; and each step is the floating-point number
``h_n`` with ``t_n + h_n == t_{n+1}`` exactly (:func:`exact_step`), so the FMU's own clock lands
on every tick. Sub-steps inside a coupling step (:meth:`TimeGrid.sub_steps`) follow the same rule
and end exactly on the tick.
"""

from __future__ import annotations

import math
from array import array
from typing import Sequence

from .errors import CosimError

_SEARCH_ULPS = 8


def exact_step(t0: float, t1: float) -> float | None:
    """The step ``h`` with ``t0 + h == t1`` in floating point; None when no float reaches ``t1``.

    ``t1 - t0`` is exact whenever both have the same sign and ``t1 <= 2 t0`` (Sterbenz), and then
    it is the answer; otherwise the sum is searched a few ulps of ``h`` either side.
    """
    h = t1 - t0
    if t0 + h == t1:
        return h
    for direction in (math.inf, -math.inf):
        candidate = h
        for _ in range(_SEARCH_ULPS):
            candidate = math.nextafter(candidate, direction)
            if t0 + candidate == t1:
                return candidate
    return None


def reachable_steps(points: Sequence[float]) -> list[tuple[float, float]]:
    """``(t_k, h_k)`` from the first point to the last with ``t_k + h_k == t_{k+1}`` exactly.

    An interior point no float step reaches exactly moves to the sum ``t_k + (t_{k+1} - t_k)`` (a
    fraction of an ulp of the step); the last point must be reached exactly.
    """
    t = points[0]
    out = []
    for k, target in enumerate(points[1:], start=1):
        h = exact_step(t, target)
        if h is None:
            if k == len(points) - 1:
                raise CosimError(
                    f"no floating-point step size takes an FMU from t = {t!r} exactly to t = {target!r}; "
                    "allowed: start and end times whose last step does not cross 0 (e.g. a start time "
                    ">= 0)"
                )
            h = target - t
        out.append((t, h))
        t = t + h
    return out


class TimeGrid:
    """The ticks ``t_0 .. t_N`` (``t_N = t_end`` exactly) and the exact steps between them."""

    def __init__(self, t_start: float, H: float, t_end: float | None = None, n_steps: int | None = None) -> None:
        self.t_start, self.H = float(t_start), float(H)
        if n_steps is None:
            n_steps = max(1, round((t_end - t_start) / H)) if t_end is not None else 0
        self.n_steps = int(n_steps)
        self.t_end = float(t_end) if t_end is not None else self.t_start + self.n_steps * self.H
        ticks = [self.t_start + n * self.H for n in range(self.n_steps)] + [self.t_end]
        pairs = reachable_steps(ticks) if self.n_steps else []
        #: t_n, as every FMU's clock reads it at the start of step n (``array``: compact, indexed as floats)
        self.ticks = array("d", [t for t, _ in pairs] + [self.t_end])
        #: h_n with ``ticks[n] + steps[n] == ticks[n + 1]`` exactly
        self.steps = array("d", [h for _, h in pairs])

    def time(self, n: int) -> float:
        """t_n; beyond the grid (a system built without an end time), ``t_start + n H``."""
        return self.ticks[n] if n <= self.n_steps else self.t_start + n * self.H

    def step(self, n: int) -> float:
        return self.steps[n] if n < self.n_steps else self.H

    def sub_steps(self, n: int, count: int) -> list[tuple[float, float]]:
        """``count`` equal sub-steps of step ``n``: ``(t, h)``, ending exactly on ``t_{n+1}``."""
        if count == 1:
            return [(self.time(n), self.step(n))]
        points = [self.time(n)] + [self.t_start + (n + k / count) * self.H for k in range(1, count)]
        points.append(self.time(n + 1))
        return reachable_steps(points)


class AdaptiveGrid(TimeGrid):
    """Ticks made one step at a time (an adaptive coupling step): :meth:`advance` appends the next.

    A step that would leave less than ``min_step`` before ``t_end`` is stretched onto ``t_end``
    when that keeps it within ``max_step``, else it stops half way to ``t_end``: the last tick is
    the stop time exactly, and no step is a sliver. ``n_steps`` counts the ticks made so far.
    """

    def __init__(self, t_start: float, t_end: float, min_step: float, max_step: float) -> None:
        super().__init__(t_start, t_end - t_start, t_end, n_steps=0)
        self.min_step, self.max_step = float(min_step), float(max_step)
        self.ticks, self.steps = array("d", [self.t_start]), array("d")

    @property
    def finished(self) -> bool:
        return self.ticks[-1] >= self.t_end

    def target(self, t: float, h: float) -> float:
        """The tick after ``t`` for a wanted step ``h``: ``t + h``, or the stop time, or half way to it."""
        left = self.t_end - t
        if left <= h or left - h < self.min_step:
            return self.t_end if left <= max(h, self.max_step) else t + 0.5 * left
        return t + h

    def advance(self, h: float) -> float:
        """Append the tick after the last one, about ``h`` later; the exact step taken."""
        t = self.ticks[-1]
        target = self.target(t, h)
        step = exact_step(t, target) if target == self.t_end else None
        if step is None:
            if target == self.t_end:
                raise CosimError(
                    f"no floating-point step size takes an FMU from t = {t!r} exactly to the stop time {target!r}"
                )
            step = target - t
        self.ticks.append(t + step)
        self.steps.append(step)
        self.n_steps = len(self.steps)
        self.H = step
        return step

    def retract(self) -> None:
        """Remove the last tick (a rejected step, to be redone with another size)."""
        self.ticks.pop()
        self.steps.pop()
        self.n_steps = len(self.steps)

    def time(self, n: int) -> float:
        return self.ticks[n]

    def step(self, n: int) -> float:
        return self.steps[n]

    def sub_steps(self, n: int, count: int) -> list[tuple[float, float]]:
        if count == 1:
            return [(self.time(n), self.step(n))]
        t0, t1 = self.time(n), self.time(n + 1)
        return reachable_steps([t0] + [t0 + k * (t1 - t0) / count for k in range(1, count)] + [t1])
