"""How the pressure on a wall is estimated (registry :data:`WALL_PRESSURES`).

The wall pressure is what a co-simulation passes to the structure (the piston load of eq. (28)),
so it must be the gas's push, bounded and positive, and its work must be the energy the wall
exchanges with the gas: the master's energy balance compares the work of the reported pressure
with the work the wall did on the particles (``wall_work_*``: ghost pairs and repulsion).

- ``"ghost_pressure"`` (default): the push of the pressure term of (21) across the wall, over the
  pairs of the real particles with their mirror ghosts, per unit area,

      p_wall = sum w_ig (p_i/rho_i^2 + p_g/rho_g^2) / B,   w_ig = m_i m_g |dW_ig/dx_i|,

  with B the same sum for a unit pressure on the initial particle set.  In the continuum limit
  B = 1 and the push is the wall pressure (for a uniform gas 2 p int_0^inf W dx = p); on a
  lattice B carries the kernel's bias (slightly below 1: a light piston, whose net load is a
  small difference of pressures, feels the bias many times over), so dividing by it makes the
  estimate exact for a uniform gas.  Positive while the
  gas pressure is (each pair pushes), exactly 0 when no particle is within a kernel support of
  the wall (a vacuum gap), bounded by the largest pressure next to the wall (times the ratio of
  the current to the initial unit push), and its work is the wall's pressure work on the gas up
  to B.  It reads the push of every pair, so the oscillation of the first particles' pressure
  after a strong reflection (wall heating) averages out, as it does in the momentum they
  exchange with the wall.  Normalising by the current unit push instead (a weighted mean of the
  pressures) weighs the heated, low-density first particle by 1/rho^2, which breaks the strong
  shock's energy balance.  The artificial viscosity's part of the ghost force is left out: a
  numerical viscous stress, switched on only while the wall approaches a particle (17), whose
  kink at zero relative velocity about doubles the sub-iterations of an implicit coupling.
- ``"wall_force"``: the whole force per unit area the wall exerts on the gas (pressure,
  artificial and physical viscosity, repulsion): its work is the wall's work on the gas exactly.
- ``"mls_limited"``: the paper's diffuse approximation (§3, "Action on the solid boundaries"), a
  linear moving-least-squares fit of the real particles' pressure extrapolated to the wall,
  limited to the range of the fitted pressures (:func:`fluid.effect_kernels.wall_interpolation`):
  bounded and positive, but it reads the first particles, whose pressure oscillates after a
  strong reflection (wall heating).
- ``"mls"``: the same fit, unlimited (the previous default): negative at a fast-withdrawing wall.

On a strong shock reflected from a wall at rest, ``ghost_pressure`` and ``wall_force`` give the
exact reflected pressure and the two fits over-shoot it (docs/measurements/fluid.md,
"Robustness", ``benchmarks/fluid/robustness.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from . import compiled
from .params import Param
from .relocated import forward

if TYPE_CHECKING:
    from .workspace import Workspace


def __getattr__(name: str) -> Any:
    """The compiled ghost push, ``ghost_pressure_push``, lives in :mod:`fluid.effect_kernels`."""
    return forward(__name__, "effect_kernels", name)


def mls_value(ws: Workspace, side: int, limited: bool) -> float:
    """The linear MLS fit of the real particles' pressure at wall ``side``."""
    return float(
        compiled.wall_interpolation(
            ws.p, ws.x, ws.m, ws.rho, ws.h, ws.n_real, ws.wall_x[side], ws.kernel_id, ws.support, limited
        )
    )


class WallPressure:
    """Base of the wall-pressure registry entries.

    ``NEEDS_PAIRS``: the estimate reads the pair list and p/rho^2 of the current state (the
    solver rebuilds them after a restore).  ``NEEDS_RATES``: it reads the rate terms' wall
    force, so the solver evaluates the rates at the current state first (once per state).
    """

    PARAMS: tuple[Param, ...] = ()
    NEEDS_PAIRS = False
    NEEDS_RATES = False

    def __init__(self, params: dict[str, Any]) -> None:
        self.params = params

    def calibrate(self, ws: Workspace) -> None:
        """Called once on the initial particle set (pairs, density and pressure current)."""

    def value(self, ws: Workspace, side: int) -> float:  # pragma: no cover - interface
        raise NotImplementedError


class GhostPressure(WallPressure):
    """The push of the pressure term of (21) across the wall (mirror-ghost pairs)."""

    NEEDS_PAIRS = True

    def calibrate(self, ws: Workspace) -> None:
        # the push of a unit pressure on the initial lattice: the kernel's lattice bias; a wall
        # without mirror ghosts (mirror_particles off) has no push to read: the limited fit
        self.unit_push = np.ones(2)
        self.has_ghosts = np.zeros(2, dtype=bool)
        for side in range(2):
            _, unit = self._push(ws, side)
            if unit > 0.0:
                self.unit_push[side] = unit
                self.has_ghosts[side] = True

    def _push(self, ws: Workspace, side: int) -> tuple[float, float]:
        pairs = ws.pairs
        return compiled.ghost_pressure_push(
            ws.m, ws.rho, ws.p_over_rho2, ws.n_real, pairs.j, pairs.i, pairs.gw, pairs.count, ws.ghost_side, side
        )

    def value(self, ws: Workspace, side: int) -> float:
        if not self.has_ghosts[side]:
            return mls_value(ws, side, limited=True)
        push, _ = self._push(ws, side)
        return push / self.unit_push[side]


class WallForcePressure(WallPressure):
    """The force per unit area the wall exerts on the gas (ghost pairs and repulsion)."""

    NEEDS_PAIRS = True
    NEEDS_RATES = True

    def value(self, ws: Workspace, side: int) -> float:
        force = float(ws.wall_force[side])  # along +x, on the gas
        return force if side == 0 else -force


class MlsPressure(WallPressure):
    """Linear moving-least-squares extrapolation of the particles' pressure (the paper's §3)."""

    LIMITED = False

    def value(self, ws: Workspace, side: int) -> float:
        return mls_value(ws, side, self.LIMITED)


class LimitedMlsPressure(MlsPressure):
    """The linear MLS extrapolation clamped to the range of the fitted pressures."""

    LIMITED = True


WALL_PRESSURES = {
    "ghost_pressure": GhostPressure,
    "wall_force": WallForcePressure,
    "mls_limited": LimitedMlsPressure,
    "mls": MlsPressure,
}
