"""Physical terms of the planar solver as switchable components (registry
:data:`PLANAR_EFFECTS`), with the parameters and phases of :mod:`fluid.effects`.

An effect that is not configured is not instantiated, so it is never evaluated.  The artificial
viscosity and the heat conduction are evaluated in the pressure term's pass over the pairs
(``FUSED``): configured, that pass computes them; left out, it does not (the solver counts each
one's evaluations).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..effect_kernels import variable_smoothing_length
from ..effects import ArtificialViscosity, BodyForce, Effect, HeatConduction, VariableSmoothingLength, WallRepulsion
from ..params import ConfigError, Param
from .effect_kernels import body_force, make_mirror_ghosts, wall_repulsion


@dataclass(frozen=True)
class PlanarSetup:
    """Facts of the initial particle set that effects derive their parameters from."""

    spacing: float  # lattice spacing [m]
    sound_speed_max: float  # largest initial sound speed [m/s]
    n_walls: int


class PlanarArtificialViscosity(ArtificialViscosity):
    """Monaghan's artificial viscosity Theta_ij, eqs. (17)–(19), in (21) and the energy
    equation (evaluated in the pressure term's pass over the pairs)."""

    FUSED = True

    def apply(self, ws) -> None:  # pragma: no cover - evaluated by the pressure kernel
        raise RuntimeError("the artificial viscosity is evaluated with the pressure term")


class PlanarMirrorParticles(Effect):
    """Type-2 virtual particles mirrored across each wall (free slip in the wall's frame), and
    across both walls of a corner of perpendicular walls."""

    PHASE = "ghosts"

    def apply(self, ws) -> None:
        ws.make_ghosts(make_mirror_ghosts)


class PlanarVariableSmoothingLength(VariableSmoothingLength):
    """Smoothing length varying with density, eq. (24) in 2D: h = h0 (rho0/rho)^(1/2)."""

    def apply(self, ws) -> None:
        variable_smoothing_length(ws.h, ws.h0, ws.rho0, ws.rho, ws.n_real, 2)


class PlanarWallRepulsion(WallRepulsion):
    """Repulsive force of the type-1 wall particles, eq. (27), for every wall (n1 = 12, n2 = 4).

    r0 = ``r0_factor`` times the lattice spacing (0.5: the lattice's own gap to a wall, so a
    gas at rest feels nothing); D = ``strength_factor`` times the largest initial c^2.
    """

    def __init__(self, params, setup):
        Effect.__init__(self, params, setup)
        if params["n1"] <= params["n2"]:
            raise ConfigError(f"effects.wall_repulsion.n1 = {params['n1']!r}: allowed is an "
                              f"integer > n2 = {params['n2']!r}")
        self.r0 = np.full(setup.n_walls, params["r0_factor"] * setup.spacing)
        self.strength = params["strength_factor"] * setup.sound_speed_max ** 2
        self.n1, self.n2 = float(params["n1"]), float(params["n2"])

    def apply(self, ws) -> None:
        wall_repulsion(ws.ax, ws.ay, ws.signal, ws.m, ws.x, ws.y, ws.vx, ws.vy, ws.h, ws.n_real,
                       ws.walls, ws.wall_active, self.r0, self.strength, self.n1, self.n2,
                       ws.wall_force, ws.wall_power)


class PlanarHeatConduction(HeatConduction):
    """Artificial heat conduction (Monaghan 1997; Price 2008) against wall heating (evaluated
    in the pressure term's pass over the pairs)."""

    FUSED = True

    def apply(self, ws) -> None:  # pragma: no cover - evaluated by the pressure kernel
        raise RuntimeError("the heat conduction is evaluated with the pressure term")


class PlanarBodyForce(BodyForce):
    """Constant body force per unit mass (gx, gy); the default is gravity along -y.  The gas
    gains the potential energy -sum_i m_i (gx x_i + gy y_i), reported as
    ``potential_energy``."""

    PARAMS = (Param("gx", float, 0.0, "acceleration along +x [m/s^2]"),
              Param("gy", float, -9.80665, "acceleration along +y [m/s^2]"))

    def __init__(self, params, setup):
        Effect.__init__(self, params, setup)
        self.gx, self.gy = params["gx"], params["gy"]
        self.g = float(np.hypot(self.gx, self.gy))

    def apply(self, ws) -> None:
        body_force(ws.ax, ws.ay, ws.signal, ws.h, ws.n_real, self.gx, self.gy)

    def energy(self, ws) -> dict:
        n = ws.n_real
        return {"potential_energy": float(-np.dot(ws.m[:n], self.gx * ws.x[:n]
                                                  + self.gy * ws.y[:n]))}


PLANAR_EFFECTS = {
    "artificial_viscosity": PlanarArtificialViscosity,
    "mirror_particles": PlanarMirrorParticles,
    "variable_smoothing_length": PlanarVariableSmoothingLength,
    "wall_repulsion": PlanarWallRepulsion,
    "heat_conduction": PlanarHeatConduction,
    "body_force": PlanarBodyForce,
}
