"""Exact solution of Sedov's point blast (the Sedov–Taylor–von Neumann blast wave).

A point release of energy E into an ideal gas of uniform density rho0 and zero pressure at rest
drives a strong shock whose radius grows as r_s(t) = (E / (alpha rho0))^(1/(j+2)) t^(2/(j+2)) in
planar (j = 1), cylindrical (j = 2) or spherical (j = 3) symmetry.  Behind it the flow is
self-similar: with lambda = r / r_s,

    rho = rho_s g(lambda),   u = u_s f(lambda),   p = p_s h(lambda),

where the post-shock state is that of a strong shock moving at D = dr_s/dt = 2 r_s / ((j+2) t):
rho_s = rho0 (gamma+1)/(gamma-1), u_s = 2 D/(gamma+1), p_s = 2 rho0 D^2/(gamma+1).

The profiles follow Sedov's closed-form integral in the parameter V (= u t / r), as evaluated by
Kamm (2000, "Evaluation of the Sedov–von Neumann–Taylor blast wave solution", LA-UR-00-6055) and
Kamm & Timmes (2007, "On efficient generation of numerically robust Sedov solutions",
LA-UR-07-2849), for the standard case: uniform initial density (omega = 0) and 1 < gamma < 2.
V runs from V0 = 2/((j+2) gamma) at the centre (lambda -> 0) to V2 = 4/((j+2)(gamma+1)) at the
shock (lambda = 1), and

    lambda = x1^-a0 x2^-a2 x3^-a1,  f = x1 lambda,
    g = x2^a3 x3^a4 x4^a5,   h = x1^(a0 j) x3^(a4 - 2 a1) x4^(1 + a5),

with x1 = a V, x2 = b (c V - 1), x3 = d (1 - e V), x4 = b (1 - c V / gamma) (all 1 at the
shock).  The energy constant is the energy integral over the self-similar profiles,

    alpha = 8 A_j / ((j+2)^2 (gamma^2 - 1)) * int_0^1 (g f^2 + h) lambda^(j-1) d lambda,

with A_j = 2, 2 pi, 4 pi (the energy of a planar blast counts both sides of the plane), so
E = alpha rho0 r_s^(j+2) / t^2.  It is evaluated by adaptive quadrature.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
from scipy.integrate import quad

from .arrays import FloatArray, FloatT

#: A_j of the energy integral: the measure of the unit sphere in j dimensions (2 for a plane:
#: both sides)
_SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}
_BISECTIONS = 200  # V is found to round-off (interval halving, vectorised)


class RadialProfile(NamedTuple):
    """Sampled fields: density, radial velocity, pressure, specific internal energy."""

    rho: FloatArray
    u: FloatArray
    p: FloatArray
    e: FloatArray


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} = {value!r}: allowed is a finite number > 0")
    return float(value)


class SedovSolution:
    """The blast wave of energy ``energy`` (per unit area / length / total, for j = 1 / 2 / 3)
    in gas of density ``rho0`` with ratio of specific heats ``gamma`` in (1, 2)."""

    def __init__(self, gamma: float, geometry: int = 2, energy: float = 1.0, rho0: float = 1.0) -> None:
        if geometry not in _SURFACE:
            raise ValueError(f"geometry = {geometry!r}: allowed are 1 (planar), 2 (cylindrical), 3 (spherical)")
        if isinstance(gamma, bool) or not isinstance(gamma, (int, float)) or not 1.0 < gamma < 2.0:
            raise ValueError(
                f"gamma = {gamma!r}: allowed is a number in (1, 2) (the standard case of the closed-form solution)"
            )
        self.gamma, self.j = float(gamma), geometry
        self.energy, self.rho0 = _positive("energy", energy), _positive("rho0", rho0)
        g, j = self.gamma, float(geometry)
        self._a0 = 2.0 / (j + 2.0)
        self._a2 = (1.0 - g) / (2.0 * (g - 1.0) + j)
        self._a1 = (j + 2.0) * g / (2.0 + j * (g - 1.0)) * (2.0 * j * (2.0 - g) / (g * (j + 2.0) ** 2) - self._a2)
        self._a3 = j / (2.0 * (g - 1.0) + j)
        self._a4 = self._a1 * (j + 2.0) / (2.0 - g)
        self._a5 = 2.0 / (g - 2.0)
        self._a = (j + 2.0) * (g + 1.0) / 4.0
        self._b = (g + 1.0) / (g - 1.0)
        self._c = (j + 2.0) * g / 2.0
        self._e = (2.0 + j * (g - 1.0)) / 2.0
        self._d = (j + 2.0) * (g + 1.0) / ((j + 2.0) * (g + 1.0) - 4.0 * self._e)
        self.v_centre = 2.0 / ((j + 2.0) * g)
        self.v_shock = 4.0 / ((j + 2.0) * (g + 1.0))

    # ------------------------------------------------------------------ self-similar profiles
    def _x(self, v: FloatT) -> tuple[FloatT, FloatT, FloatT, FloatT]:
        return (
            self._a * v,
            self._b * (self._c * v - 1.0),
            self._d * (1.0 - self._e * v),
            self._b * (1.0 - self._c * v / self.gamma),
        )

    def profiles(self, v: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(lambda, f, g, h)`` at parameter values ``v`` in [v_centre, v_shock]."""
        x1, x2, x3, x4 = self._x(np.asarray(v, dtype=float))
        with np.errstate(divide="ignore"):  # x2 = 0 at the centre: lambda = 0, g = 0
            lam = x1**-self._a0 * x2**-self._a2 * x3**-self._a1
            g = x2**self._a3 * x3**self._a4 * x4**self._a5
        h = x1 ** (self._a0 * self.j) * x3 ** (self._a4 - 2.0 * self._a1) * x4 ** (1.0 + self._a5)
        return lam, x1 * lam, g, h

    def _v_at(self, lam: FloatArray) -> FloatArray:
        """V where lambda(V) = ``lam`` (lambda grows monotonically from 0 to 1 over the range)."""
        low = np.full(lam.shape, self.v_centre)
        high = np.full(lam.shape, self.v_shock)
        for _ in range(_BISECTIONS):
            mid = 0.5 * (low + high)
            above = self.profiles(mid)[0] > lam
            high = np.where(above, mid, high)
            low = np.where(above, low, mid)
            if np.all(high - low <= 4.0 * np.finfo(float).eps * high):
                break
        return 0.5 * (low + high)

    @cached_property
    def energy_integral(self) -> float:
        """int_0^1 (g f^2 + h) lambda^(j-1) d lambda over the self-similar profiles.

        Integrated in s with x2 = s^k, k = -1/a2: towards the centre lambda ~ x2^-a2 = s, so
        the integrand, singular in V there (d lambda/dV ~ x2^(-a2-1)), is smooth in s.
        """
        k = -1.0 / self._a2
        scale = k / (self._b * self._c)  # dV/ds = scale s^(k-1)

        def integrand(s: float) -> float:
            sk = s**k
            x1, _, x3, x4 = self._x((1.0 + sk / self._b) / self._c)
            lam_over_s = x1**-self._a0 * x3**-self._a1
            lam = lam_over_s * s
            g = sk**self._a3 * x3**self._a4 * x4**self._a5
            h = x1 ** (self._a0 * self.j) * x3 ** (self._a4 - 2.0 * self._a1) * x4 ** (1.0 + self._a5)
            dlam_ds = lam_over_s * (1.0 + sk * scale * (-self._a0 * self._a / x1 + self._a1 * self._d * self._e / x3))
            return (g * (x1 * lam) ** 2 + h) * lam ** (self.j - 1) * dlam_ds

        value, _ = quad(integrand, 0.0, 1.0, limit=400, epsabs=0.0, epsrel=1e-13)
        return value

    @property
    def alpha(self) -> float:
        """The energy constant: E = alpha rho0 r_s^(j+2) / t^2."""
        j, g = self.j, self.gamma
        return 8.0 * _SURFACE[j] / ((j + 2.0) ** 2 * (g * g - 1.0)) * self.energy_integral

    # ------------------------------------------------------------------ physical solution
    def shock_radius(self, t: float) -> float:
        """r_s(t) = (E / (alpha rho0))^(1/(j+2)) t^(2/(j+2))."""
        t = _positive("t", t)
        return (self.energy / (self.alpha * self.rho0)) ** (1.0 / (self.j + 2)) * t ** (2.0 / (self.j + 2))

    def shock_speed(self, t: float) -> float:
        return 2.0 * self.shock_radius(t) / ((self.j + 2) * t)

    def post_shock(self, t: float) -> RadialProfile:
        """The state just behind the shock (strong-shock Rankine–Hugoniot conditions)."""
        g, speed = self.gamma, self.shock_speed(t)
        rho = self.rho0 * (g + 1.0) / (g - 1.0)
        p = 2.0 * self.rho0 * speed * speed / (g + 1.0)
        return RadialProfile(
            np.array(rho), np.array(2.0 * speed / (g + 1.0)), np.array(p), np.array(p / ((g - 1.0) * rho))
        )

    def sample(self, r: npt.ArrayLike, t: float) -> RadialProfile:
        """Density, radial velocity, pressure and specific internal energy at radii ``r`` (>= 0).

        Ahead of the shock the gas is at rest at rho0 with p = 0 and e = 0; at the centre the
        density and velocity are 0 and the pressure is finite.
        """
        radii = np.abs(np.asarray(r, dtype=float))
        shock, post = self.shock_radius(t), self.post_shock(t)
        lam = radii / shock
        inside = lam < 1.0
        rho = np.full(radii.shape, self.rho0)
        u, p, e = np.zeros(radii.shape), np.zeros(radii.shape), np.zeros(radii.shape)
        if inside.any():
            _, f, g, h = self.profiles(self._v_at(lam[inside]))
            rho[inside] = post.rho * g
            u[inside] = post.u * f
            p[inside] = post.p * h
            with np.errstate(divide="ignore", invalid="ignore"):
                e[inside] = np.where(g > 0.0, p[inside] / ((self.gamma - 1.0) * rho[inside]), np.inf)
        return RadialProfile(rho, u, p, e)
