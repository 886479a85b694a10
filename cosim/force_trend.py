"""The fluid's force on the time scale the structure answers to, and what a step left unresolved.

The force a fluid FMU reports at the communication points carries content far faster than the
structure can follow: an SPH wall pressure oscillates at the particle scale (a ±10–25 N wall mode
of ~30 µs period on the seed case, against the piston's 14 ms period), and a staggered scheme's
own step pattern shows in it (a wall held over a step of one size, then of another, leaves a
sawtooth of the steps' period). Its raw second difference is then no measure of the force's
curvature that a smaller coupling step would resolve better: it stays as large when the step
shrinks, and an adaptive step driven by it shrinks for nothing.

:class:`ForceTrend` separates the two, per coupling step ``[t_n, t_n + h]`` with the fluid's force
``F_{n+1}`` at its end:

- the **unresolved change** ``u_n = |F_{n+1} - F_n - (F_n - F_{n-1}) h / h_{n-1}|``: how far the
  step's force departs from the straight line through the two before it, the divided second
  difference of unequal steps times ``h (h + h_{n-1}) / 2``. On a force the steps resolve it is
  ``F'' h^2`` and small; across a jump ``J`` inside the step (a shock reaching the piston) it is
  ``J``, whatever the step. A jump at an unknown place in the step gives the structure an impulse
  error of ``h J (theta - 1/2)``, ``theta`` uniform in ``[0, 1]``: ``h J / 4`` on average
  (:data:`JUMP_IMPULSE`), which no smooth-force estimate sees, which is one event rather than a
  rate, and which only a smaller step around it reduces. Fast content (the wall mode) shows in
  it too, as a change of its amplitude whatever the step: small against one event's share of a
  tolerance.
- the **trend**: the divided second difference, low-passed (an exponential moving average, weight
  ``1 - exp(-cutoff h)`` per step). The cutoff is ``CUTOFF_FACTOR`` times the displacement
  error's bandwidth ``k / (m r)`` (``r`` the error equation's fastest rate: ``omega`` for an
  oscillator, ``c / m`` for an overdamped one; the bandwidth is then ``omega``, or ``k / c``), at
  least ``CUTOFF_FACTOR / duration``: content the structure moves with passes within 0.5 % in
  amplitude, content it does not answer is attenuated like ``cutoff / frequency`` — less than the
  structure attenuates it (like the square), so the trend over-estimates rather than misses what
  moves the structure. Its curvature times ``h^2`` is what ramping the force linearly over the
  steps gets wrong on that scale, step after step, and it falls like ``h^2`` as the step shrinks.
"""

from __future__ import annotations

import math

#: the trend's cutoff over the displacement error's bandwidth
CUTOFF_FACTOR = 10.0
#: the mean impulse error over h of a force jump of 1 at a uniformly distributed place in a step
JUMP_IMPULSE = 0.25


def cutoff(mass: float, stiffness: float, rate: float, duration: float) -> float:
    """The trend's cutoff [1/s]: :data:`CUTOFF_FACTOR` times the larger of the displacement error's
    bandwidth ``stiffness / (mass rate)`` and ``1 / duration`` (a structure without a spring)."""
    bandwidth = max(stiffness, 0.0) / (mass * rate) if rate > 0.0 else 0.0
    return CUTOFF_FACTOR * max(bandwidth, 1.0 / duration)


class ForceTrend:
    """The low-passed curvature of a force sampled at unequal steps, and each step's unresolved
    change; plain values only, so that a rolled-back step restores it by copying its attributes."""

    def __init__(self, force: float) -> None:
        self.force = force  #: F_n
        self.curvature = 0.0  #: the low-passed curvature [N/s^2]
        self._last_slope: float | None = None  #: (F_n - F_{n-1}) / h_{n-1}
        self._last_step = 0.0

    def advance(self, h: float, force: float, cutoff: float) -> float:
        """Take the step's end force; return the step's unresolved change [N] (0 for the first)."""
        slope = (force - self.force) / h
        unresolved = 0.0
        if self._last_slope is not None:
            raw = 2.0 * (slope - self._last_slope) / (h + self._last_step)
            unresolved = abs(raw) * h * (h + self._last_step) / 2.0
            self.curvature += -math.expm1(-cutoff * h) * (raw - self.curvature)
        self.force, self._last_slope, self._last_step = force, slope, h
        return unresolved
