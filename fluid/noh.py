"""Exact solution of Noh's implosion (Noh 1987, J. Comput. Phys. 72, 78–120).

Cold ideal gas (p = 0) of density rho0 streams at speed u0 towards the origin (a plane, an axis
or a point: planar j = 1, cylindrical j = 2, spherical j = 3).  A shock forms at the origin and
runs out at D = (gamma - 1) u0 / 2; behind it the gas is at rest with

    rho = rho0 ((gamma + 1)/(gamma - 1))^j,   e = u0^2 / 2,   p = (gamma - 1) rho e,

and ahead of it the converging stream is compressed geometrically, rho = rho0 (1 + u0 t / r)^(j-1),
u = -u0, p = 0.  For gamma = 5/3 in 2D: post-shock density 16, pressure 16/3, shock speed 1/3.
Numerical solutions dip below the post-shock density at the origin ("wall heating": the entropy
made by the start-up of the shock stays with the first particles).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .sedov import RadialProfile


class NohSolution:
    """Noh's implosion in ``geometry`` j = 1, 2 or 3 with inflow speed ``u0`` and density ``rho0``."""

    def __init__(self, gamma: float = 5.0 / 3.0, geometry: int = 2, u0: float = 1.0, rho0: float = 1.0) -> None:
        if geometry not in (1, 2, 3):
            raise ValueError(f"geometry = {geometry!r}: allowed are 1 (planar), 2 (cylindrical), 3 (spherical)")
        for name, value, low in (("gamma", gamma, 1.0), ("u0", u0, 0.0), ("rho0", rho0, 0.0)):
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or value <= low
            ):
                raise ValueError(f"{name} = {value!r}: allowed is a finite number > {low:g}")
        self.gamma, self.j, self.u0, self.rho0 = float(gamma), geometry, float(u0), float(rho0)

    @property
    def shock_speed(self) -> float:
        return 0.5 * (self.gamma - 1.0) * self.u0

    @property
    def post_shock_density(self) -> float:
        return self.rho0 * ((self.gamma + 1.0) / (self.gamma - 1.0)) ** self.j

    @property
    def post_shock_pressure(self) -> float:
        return (self.gamma - 1.0) * self.post_shock_density * 0.5 * self.u0**2

    def shock_radius(self, t: float) -> float:
        return self.shock_speed * t

    def sample(self, r: npt.ArrayLike, t: float) -> RadialProfile:
        """Density, radial velocity (negative: inwards), pressure and e at radii ``r``, time t."""
        radii = np.abs(np.asarray(r, dtype=float))
        inside = radii < self.shock_radius(t)
        with np.errstate(divide="ignore"):
            stream = self.rho0 * (1.0 + self.u0 * t / radii) ** (self.j - 1)
        rho = np.where(inside, self.post_shock_density, stream)
        u = np.where(inside, 0.0, -self.u0)
        p = np.where(inside, self.post_shock_pressure, 0.0)
        e = np.where(inside, 0.5 * self.u0**2, 0.0)
        return RadialProfile(rho, u, p, e)
