"""Physical terms of the planar solver as switchable components (registry
:data:`PLANAR_EFFECTS`), with the parameters and phases of :mod:`fluid.effects`.

An effect that is not configured is not instantiated, so it is never evaluated.  The artificial
viscosity and the heat conduction are evaluated in the pressure term's pass over the pairs
(``FUSED``): configured, that pass computes them; left out, it does not (the solver counts each
one's evaluations).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..effect_kernels import variable_smoothing_length
from ..effects import (
    ArtificialViscosity,
    BaseEffect,
    HeatConduction,
    VariableSmoothingLength,
    WallRepulsion,
    repulsion_exponents,
)
from ..params import Param
from .effect_kernels import body_force, make_mirror_ghosts, repulsion_energy, wall_repulsion
from .workspace import PlanarWorkspace


@dataclass(frozen=True)
class PlanarSetup:
    """Facts of the initial particle set that effects derive their parameters from."""

    spacing: float  # lattice spacing [m]
    sound_speed_max: float  # largest initial sound speed [m/s]
    n_walls: int
    finite_walls: tuple[bool, ...] = ()  # per wall: a finite one (the face of an obstacle)


class PlanarEffect(BaseEffect[PlanarWorkspace, PlanarSetup]):
    """Base of the planar effect registry entries.  A ``FUSED`` effect is evaluated in the
    pressure term's pass over the pairs (:func:`pressure_pass_terms`), never by ``apply``."""

    FUSED = False


class PlanarArtificialViscosity(PlanarEffect):
    """Monaghan's artificial viscosity Theta_ij, eqs. (17)–(19), in (21) and the energy
    equation (evaluated in the pressure term's pass over the pairs)."""

    PARAMS = ArtificialViscosity.PARAMS
    FUSED = True

    def __init__(self, params: Mapping[str, Any], setup: PlanarSetup) -> None:
        super().__init__(params, setup)
        self.a: float = params["a"]
        self.b: float = params["b"]
        self.phi_factor: float = params["phi_factor"]

    def apply(self, ws: PlanarWorkspace) -> None:  # pragma: no cover - run by pair_rates
        raise RuntimeError("the artificial viscosity is evaluated with the pressure term")


class PlanarMirrorParticles(PlanarEffect):
    """Type-2 virtual particles mirrored across each wall (free slip in the wall's frame), and
    across both walls of a corner of perpendicular walls."""

    PHASE = "ghosts"

    def apply(self, ws: PlanarWorkspace) -> None:
        ws.make_ghosts(make_mirror_ghosts)


class PlanarVariableSmoothingLength(PlanarEffect):
    """Smoothing length varying with density, eq. (24) in 2D: h = h0 (rho0/rho)^(1/2), and
    at least ``min_ratio`` h0.

    Under a compression along one direction only (a planar shock in a channel) the spacing
    across stays the initial one while (24) shrinks h as rho^(-1/2): below ~0.85 of the spacing
    across, the rows of the squeezed lattice buckle (neighbours along a row displaced to
    alternate sides), growing from round-off at a rate that falls steeply with h over that
    spacing (docs/measurements/planar.md).  A lower bound keeps the rows coupled; 0 (the
    default) is (24) as printed.
    """

    PARAMS = VariableSmoothingLength.PARAMS
    PHASE = "smoothing"

    def __init__(self, params: Mapping[str, Any], setup: PlanarSetup) -> None:
        super().__init__(params, setup)
        self.min_ratio: float = params["min_ratio"]

    def apply(self, ws: PlanarWorkspace) -> None:
        variable_smoothing_length(ws.h, ws.h0, ws.rho0, ws.rho, ws.n_real, 2, self.min_ratio)


class PlanarWallRepulsion(PlanarEffect):
    """Repulsive force of the type-1 wall particles, eq. (27), for every wall (n1 = 12, n2 = 4).

    r0 = ``r0_factor`` times the lattice spacing (0.5: the lattice's own gap to a wall, so a
    gas at rest feels nothing); D = ``strength_factor`` times the largest initial c^2.  Its
    potential is ``repulsion_energy``, part of the gas's ``total_energy``.
    """

    PARAMS = WallRepulsion.PARAMS
    ENERGY_KEY = "repulsion_energy"

    def __init__(self, params: Mapping[str, Any], setup: PlanarSetup) -> None:
        super().__init__(params, setup)
        self.n1, self.n2 = repulsion_exponents(params)
        self.r0 = np.full(setup.n_walls, params["r0_factor"] * setup.spacing)
        self.strength: float = params["strength_factor"] * setup.sound_speed_max**2
        self.active = self.repelling(setup)

    def repelling(self, setup: PlanarSetup) -> np.ndarray:
        """Per wall, whether it repels: every wall."""
        return np.ones(setup.n_walls, dtype=np.bool_)

    def apply(self, ws: PlanarWorkspace) -> None:
        before = ws.wall_force.copy()
        wall_repulsion(
            ws.ax,
            ws.ay,
            ws.signal,
            ws.m,
            ws.x,
            ws.y,
            ws.vx,
            ws.vy,
            ws.h,
            ws.n_real,
            ws.walls,
            ws.segments,
            ws.period,
            self.active,
            self.r0,
            self.strength,
            self.n1,
            self.n2,
            ws.wall_force,
            ws.wall_power,
        )
        ws.repulsion_force += ws.wall_force - before

    def energy(self, ws: PlanarWorkspace) -> dict[str, float]:
        energy = repulsion_energy(
            ws.m,
            ws.x,
            ws.y,
            ws.n_real,
            ws.walls,
            ws.segments,
            ws.period,
            self.active,
            self.r0,
            self.strength,
            self.n1,
            self.n2,
        )
        return {self.ENERGY_KEY: float(energy)}


class PlanarObstacleRepulsion(PlanarWallRepulsion):
    """The repulsive force (27) of the finite walls only, the faces of obstacles (dimension 2).

    It keeps a gas flowing along a face or round a corner out of the solid, where the mirrors'
    push vanishes at the face; the whole walls are left to their mirrors (a piston's load is then
    all the pressure term's push).  Parameters as ``wall_repulsion``; its potential is
    ``obstacle_repulsion_energy``."""

    ENERGY_KEY = "obstacle_repulsion_energy"

    def repelling(self, setup: PlanarSetup) -> np.ndarray:
        return np.array(setup.finite_walls, dtype=np.bool_).reshape(setup.n_walls)


class PlanarHeatConduction(PlanarEffect):
    """Artificial heat conduction (Monaghan 1997; Price 2008) against wall heating (evaluated
    in the pressure term's pass over the pairs)."""

    PARAMS = HeatConduction.PARAMS
    FUSED = True

    def __init__(self, params: Mapping[str, Any], setup: PlanarSetup) -> None:
        super().__init__(params, setup)
        self.alpha: float = params["alpha"]
        self.alpha_pressure: float = params["alpha_pressure"]

    def apply(self, ws: PlanarWorkspace) -> None:  # pragma: no cover - run by pair_rates
        raise RuntimeError("the heat conduction is evaluated with the pressure term")


class PlanarBodyForce(PlanarEffect):
    """Constant body force per unit mass (gx, gy); the default is gravity along -y.  The gas
    gains the potential energy -sum_i m_i (gx x_i + gy y_i), reported as
    ``potential_energy``."""

    PARAMS = (
        Param("gx", float, 0.0, "acceleration along +x [m/s^2]"),
        Param("gy", float, -9.80665, "acceleration along +y [m/s^2]"),
    )

    def __init__(self, params: Mapping[str, Any], setup: PlanarSetup) -> None:
        super().__init__(params, setup)
        self.gx: float = params["gx"]
        self.gy: float = params["gy"]

    def apply(self, ws: PlanarWorkspace) -> None:
        body_force(ws.ax, ws.ay, ws.signal, ws.h, ws.n_real, self.gx, self.gy)

    def energy(self, ws: PlanarWorkspace) -> dict[str, float]:
        n = ws.n_real
        return {"potential_energy": float(-np.dot(ws.m[:n], self.gx * ws.x[:n] + self.gy * ws.y[:n]))}


#: the arguments of :func:`fluid.planar.pair_kernels.pair_rates` that switch the fused effects
PressurePassTerms = tuple[bool, float, float, float, bool, float, float]


def pressure_pass_terms(effects: Mapping[str, PlanarEffect]) -> PressurePassTerms:
    """``(viscous, a, b, phi_factor, conduct, alpha, alpha_pressure)`` of the pressure term's
    pass over the pairs for the configured ``effects``: an effect left out is switched off."""
    av = effects.get("artificial_viscosity")
    heat = effects.get("heat_conduction")
    viscosity = (
        (True, av.a, av.b, av.phi_factor) if isinstance(av, PlanarArtificialViscosity) else (False, 0.0, 0.0, 1.0)
    )
    conduction = (
        (True, heat.alpha, heat.alpha_pressure) if isinstance(heat, PlanarHeatConduction) else (False, 0.0, 0.0)
    )
    return viscosity + conduction


PLANAR_EFFECTS: dict[str, type[PlanarEffect]] = {
    "artificial_viscosity": PlanarArtificialViscosity,
    "mirror_particles": PlanarMirrorParticles,
    "variable_smoothing_length": PlanarVariableSmoothingLength,
    "wall_repulsion": PlanarWallRepulsion,
    "obstacle_repulsion": PlanarObstacleRepulsion,
    "heat_conduction": PlanarHeatConduction,
    "body_force": PlanarBodyForce,
}
