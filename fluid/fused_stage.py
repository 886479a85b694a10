"""The usual stage in one compiled call (:mod:`fluid.stage_kernels` says why): when it applies,
and the call with the solver's workspace."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from . import compiled
from .density import SummationDensity
from .effects import ArtificialViscosity, Effect, MirrorParticles, VariableSmoothingLength
from .verlet_list import VerletPairList

if TYPE_CHECKING:
    from .density import DensityModel
    from .workspace import Workspace


class FusedStage:
    """Variable h (24) or none, mirror ghosts, the reused pair list, summation density (10), the
    equation of state and the pressure with the artificial viscosity, in one call.

    Counted like the separate calls (one evaluation of each component per stage); their time is
    recorded jointly, under the components' names joined by ``"+"``.
    """

    def __init__(
        self,
        smoothing: list[tuple[str, Effect]],
        ghosts: list[tuple[str, Effect]],
        viscosity_name: str,
        viscosity: ArtificialViscosity,
        own_share: float,
        gamma: float,
    ) -> None:
        self._smoothing = bool(smoothing)
        #: the smoothing effect's floor on h / h0 (0: none)
        self._min_ratio = 0.0
        for _, effect in smoothing:
            assert isinstance(effect, VariableSmoothingLength)  # the only smoothing effect fused
            self._min_ratio = effect.min_ratio
        self._viscosity = viscosity
        self._own_share = own_share
        self._gamma = gamma
        self.names = (
            *(name for name, _ in smoothing),
            ghosts[0][0],
            "neighbour_search",
            "density",
            "pressure",
            viscosity_name,
        )
        self.key = "+".join(self.names)

    @classmethod
    def of(
        cls,
        phases: dict[str, list[tuple[str, Effect]]],
        density: DensityModel,
        parallel: bool,
        own_share: float,
        gamma: float,
    ) -> FusedStage | None:
        """The fused stage of a solver's components, or None when they are not the usual ones
        (threads, another density model, other smoothing or ghost effects, the artificial
        viscosity not the first rate effect)."""
        smoothing, ghosts, rates = phases["smoothing"], phases["ghosts"], phases["rates"]
        usual = (
            not parallel
            and type(density) is SummationDensity
            and all(type(effect) is VariableSmoothingLength for _, effect in smoothing)
            and len(smoothing) <= 1
            and len(ghosts) == 1
            and type(ghosts[0][1]) is MirrorParticles
            and bool(rates)
            and isinstance(rates[0][1], ArtificialViscosity)
        )
        if not usual:
            return None
        name, viscosity = rates[0]
        assert isinstance(viscosity, ArtificialViscosity)  # checked just above
        return cls(smoothing, ghosts, name, viscosity, own_share, gamma)

    def evaluate(self, ws: Workspace, evaluations: dict[str, int], seconds: dict[str, float]) -> bool:
        """The stage's particle set and pressure terms, counted; False (nothing counted) when the
        separate calls must make them: the pair list must search again, or an array must grow."""
        pairs = ws.pairs
        # the call does what VerletPairList.build does when the ranges hold: another pair list
        # (a subclass that checks or counts its builds) is built by its own build
        if type(pairs) is not VerletPairList or not pairs.kept:
            return False
        start = time.perf_counter()
        av = self._viscosity
        n_ghosts, n_pairs = compiled.particle_set_and_pressure(
            self._smoothing,
            self._min_ratio,
            ws.x,
            ws.v,
            ws.m,
            ws.e,
            ws.h,
            ws.rho,
            ws.h0,
            ws.rho0,
            ws.n_real,
            ws.wall_x,
            ws.wall_v,
            ws.wall_active,
            ws.ghost_src,
            ws.ghost_side,
            pairs.order,
            pairs.in_index_order,
            pairs.right_count,
            pairs.left_count,
            pairs.span,
            pairs.end_ranks,
            ws.kernel_id,
            ws.support,
            ws.pair_h_id,
            pairs.i,
            pairs.j,
            pairs.dx,
            pairs.w,
            pairs.gw,
            self._gamma,
            ws.p,
            ws.c,
            ws.signal,
            ws.p_over_rho2,
            ws.acc,
            ws.dedt,
            self._own_share,
            av.a,
            av.b,
            av.phi_factor,
            ws.wall_force,
            ws.wall_power,
            pairs.ea,
            pairs.eb,
        )
        if n_pairs < 0:
            return False
        ws.n_total = ws.n_real + n_ghosts
        pairs.count = n_pairs
        seconds[self.key] = seconds.get(self.key, 0.0) + time.perf_counter() - start
        for name in self.names:
            evaluations[name] = evaluations.get(name, 0) + 1
        return True
