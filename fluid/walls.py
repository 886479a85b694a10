"""Wall motion over an advance interval: the small value :class:`WallPath`."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .params import ConfigError


@dataclass(frozen=True)
class WallPath:
    """Position and velocity of a moving wall on [t0, t1], cheap to evaluate at any stage time.

    ``kind`` is ``"linear"`` (x and v each interpolated linearly between the ends: what a
    co-simulation master knows from two communication points) or ``"hermite"`` (the cubic
    Hermite x(t) through (x0, v0) and (x1, v1), with v = dx/dt exactly, so the wall's work is
    consistent with its displacement).  Use :meth:`linear`, :meth:`hermite` or :meth:`at_rest`.
    """

    t0: float
    t1: float
    x0: float
    x1: float
    v0: float
    v1: float
    kind: str = "linear"

    def __post_init__(self) -> None:
        for name in ("t0", "t1", "x0", "x1", "v0", "v1"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ConfigError(f"WallPath.{name} = {value!r}: allowed is a finite number")
        if not self.t1 >= self.t0:
            raise ConfigError(f"WallPath.t1 = {self.t1!r}: allowed is a number >= t0 = {self.t0!r}")
        if self.kind not in ("linear", "hermite"):
            raise ConfigError(f"WallPath.kind = {self.kind!r}: allowed are 'linear', 'hermite'")

    @classmethod
    def linear(cls, t0: float, t1: float, x0: float, x1: float, v0: float, v1: float) -> WallPath:
        return cls(float(t0), float(t1), float(x0), float(x1), float(v0), float(v1), "linear")

    @classmethod
    def hermite(cls, t0: float, t1: float, x0: float, x1: float, v0: float, v1: float) -> WallPath:
        return cls(float(t0), float(t1), float(x0), float(x1), float(v0), float(v1), "hermite")

    @classmethod
    def at_rest(cls, t0: float, t1: float, x: float) -> WallPath:
        return cls(float(t0), float(t1), float(x), float(x), 0.0, 0.0, "linear")

    def velocity_range(self) -> tuple[float, float]:
        """Smallest and largest wall velocity on [t0, t1] (exact: v is linear or quadratic in t)."""
        ends = (self.v0, self.v1)
        if self.kind == "linear" or self.t1 == self.t0:
            return min(ends), max(ends)
        # hermite: v(s) = a s^2 + b s + c on s in [0, 1]
        rate = (self.x1 - self.x0) / (self.t1 - self.t0)
        a = -6.0 * rate + 3.0 * self.v0 + 3.0 * self.v1
        b = 6.0 * rate - 4.0 * self.v0 - 2.0 * self.v1
        values = list(ends)
        if a != 0.0 and 0.0 < -b / (2.0 * a) < 1.0:
            s = -b / (2.0 * a)
            values.append(a * s * s + b * s + self.v0)
        return min(values), max(values)

    def at(self, t: float) -> tuple[float, float]:
        """``(x, v)`` at time ``t`` in [t0, t1]."""
        span = self.t1 - self.t0
        if span == 0.0:
            return self.x0, self.v0
        s = (t - self.t0) / span
        if self.kind == "linear":
            return self.x0 + s * (self.x1 - self.x0), self.v0 + s * (self.v1 - self.v0)
        s2, s3 = s * s, s * s * s
        dx = self.x1 - self.x0
        x = (
            (2 * s3 - 3 * s2 + 1) * self.x0
            + (s3 - 2 * s2 + s) * span * self.v0
            + (-2 * s3 + 3 * s2) * self.x1
            + (s3 - s2) * span * self.v1
        )
        v = (6 * s - 6 * s2) * dx / span + (3 * s2 - 4 * s + 1) * self.v0 + (3 * s2 - 2 * s) * self.v1
        return x, v
