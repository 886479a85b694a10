"""How the load of the gas on a wall is estimated in the plane (registry
:data:`PLANAR_WALL_PRESSURES`).

A load is the normal force per unit depth [N/m] with which the gas pushes a wall out of the gas
(positive when it pushes); the mean pressure on the wall is that over the wall's face length.

- ``"ghost_pressure"`` (default): the normal push of the pressure term of (21) of the wall's
  mirror ghosts on the gas, sum m_i m_g (p_i/rho_i^2 + p_g/rho_g^2) |f_ig| (x_ig . n), divided by
  the same sum for a unit pressure on the initial particle set, B, and times the face length L:
  in the continuum B = L (the push of a uniform gas is p L), on a lattice B carries the kernel's
  bias, so a uniform gas gets its pressure exactly.  The pairs of the mirrors are the pairs across
  the wall's line, so the push is also the pressure the gas carries across a line parallel to the
  wall: at rest, what momentum balance leaves for any load the particles exchange with the wall.
  The planar form of :mod:`fluid.wall_pressure`'s default (why this estimate: see there).
- ``"ghost_mean_pressure"``: the same push divided by the unit push of the current particles,
  times L: the mean pressure of the gas the ghosts mirror, weighted as the push weights it: its
  summation-density pressure.  On a lattice squeezed along the wall's normal only (the seed case's
  reflected shock at a held piston, 3.8 times) that reads above what the gas carries across the
  lattice and pushes the wall with (the summation density 2.5 % above the nominal one at h =
  1.3 dx, the push 2.5 % below; docs/measurements/planar.md): not the momentum the particles
  exchange with the wall, and its work is not the wall's.
- ``"wall_force"``: the normal component of the whole force the wall exerts on the gas (ghost
  pairs with the artificial viscosity, and the repulsion (27)): its work is the wall's work.

A wall without mirror ghosts (``mirror_particles`` off) has no push to read: its
``"ghost_pressure"`` is the whole force.  A wall that repels by (27) (``wall_repulsion``,
``obstacle_repulsion``) adds the normal push of its repulsion to either push estimate, so that
the load's work is the work the wall does on the gas with its repulsion.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..arrays import FloatArray
from ..params import Param
from .kernels import ghost_pressure_push
from .workspace import PlanarWorkspace


class PlanarWallPressure:
    """Base of the registry entries (``NEEDS_RATES``: the estimate reads the rates' wall force)."""

    PARAMS: tuple[Param, ...] = ()
    NEEDS_RATES = False

    def __init__(self, params: dict[str, Any], face_lengths: Sequence[float] | FloatArray) -> None:
        self.params = params
        self.face_lengths = np.asarray(face_lengths, dtype=float)

    def calibrate(self, ws: PlanarWorkspace) -> None:
        """Called once on the initial particle set (pairs, density and pressure current)."""

    def load(self, ws: PlanarWorkspace, wall: int) -> float:  # pragma: no cover - interface
        raise NotImplementedError


class WholeForceLoad(PlanarWallPressure):
    """The normal component of the force the wall exerts on the gas (ghost pairs, repulsion)."""

    NEEDS_RATES = True

    def load(self, ws: PlanarWorkspace, wall: int) -> float:
        return float(ws.wall_force[wall, 0] * ws.walls[wall, 2] + ws.wall_force[wall, 1] * ws.walls[wall, 3])


class GhostPressureLoad(PlanarWallPressure):
    """The normal push of the pressure term of (21) across the wall (mirror-ghost pairs)."""

    def calibrate(self, ws: PlanarWorkspace) -> None:
        n_walls = ws.walls.shape[0]
        self.unit_push = np.ones(n_walls)
        self.has_ghosts = np.zeros(n_walls, dtype=bool)
        for wall in range(n_walls):
            _, unit = self._push(ws, wall)
            if unit > 0.0:
                self.unit_push[wall] = unit
                self.has_ghosts[wall] = True
        # the repulsion's force comes with the rates
        self.NEEDS_RATES = not self.has_ghosts.all() or bool(ws.repelled.any())
        self._whole = WholeForceLoad({}, self.face_lengths)

    @staticmethod
    def _repulsion(ws: PlanarWorkspace, wall: int) -> float:
        """The normal push of the wall's repulsion (27) on the gas (0 without one)."""
        if not ws.repelled[wall]:
            return 0.0
        return float(ws.repulsion_force[wall, 0] * ws.walls[wall, 2] + ws.repulsion_force[wall, 1] * ws.walls[wall, 3])

    def _push(self, ws: PlanarWorkspace, wall: int) -> tuple[float, float]:
        p = ws.pairs
        return ghost_pressure_push(
            ws.m,
            ws.rho,
            ws.p_over_rho2,
            ws.n_real,
            p.i,
            p.j,
            p.dx,
            p.dy,
            p.f,
            p.count,
            ws.ghost_wall,
            ws.ghost_wall2,
            ws.walls,
            wall,
        )

    def load(self, ws: PlanarWorkspace, wall: int) -> float:
        if not self.has_ghosts[wall]:
            return self._whole.load(ws, wall)
        push, _ = self._push(ws, wall)
        return float(push / self.unit_push[wall] * self.face_lengths[wall]) + self._repulsion(ws, wall)


class GhostMeanPressureLoad(GhostPressureLoad):
    """The pressure term's push across the wall over its push at unit pressure now: the mean
    pressure of the mirrored gas (times the face length)."""

    def load(self, ws: PlanarWorkspace, wall: int) -> float:
        if not self.has_ghosts[wall]:
            return self._whole.load(ws, wall)
        push, unit = self._push(ws, wall)
        return (float(push / unit * self.face_lengths[wall]) if unit > 0.0 else 0.0) + self._repulsion(ws, wall)


PLANAR_WALL_PRESSURES: dict[str, type[PlanarWallPressure]] = {
    "ghost_pressure": GhostPressureLoad,
    "ghost_mean_pressure": GhostMeanPressureLoad,
    "wall_force": WholeForceLoad,
}
