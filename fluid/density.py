"""Density models (registry :data:`DENSITY_MODELS`): summation (10), normalised (14), continuity (13).

A model's ``compute(ws)`` sets the density of the real particles and ghosts for the current
stage from the pair list; a model with ``INTEGRATED = True`` instead integrates the density in
time and supplies ``rate(ws)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .compiled import continuity_rate, copy_to_ghosts, shepard_normalise
from .params import Param

if TYPE_CHECKING:
    from .workspace import Workspace


class DensityModel:
    """Base of the density registry entries."""

    PARAMS: tuple[Param, ...] = ()
    INTEGRATED = False

    def __init__(self, params: dict[str, Any]) -> None:
        self.params = params

    def compute(self, ws: Workspace) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def rate(self, ws: Workspace) -> None:
        """Density rate (only for integrated models)."""


class SummationDensity(DensityModel):
    """Density by summation over the neighbours, eq. (10)."""

    def compute(self, ws: Workspace) -> None:
        pairs = ws.pairs
        ws.kernels.summation_density(
            ws.rho,
            ws.m,
            ws.h,
            ws.ghost_src,
            ws.n_real,
            ws.n_total,
            ws.kernel_id,
            ws.pair_h_id,
            pairs.i,
            pairs.j,
            pairs.w,
            pairs.count,
        )


class NormalisedDensity(DensityModel):
    """Normalised summation density, eq. (14), with the rho_j of the same-stage summation (10).

    Taking rho_j from (10) of the same stage keeps the density a function of the positions.
    On a uniform lattice this equals (10) (the kernel's discrete bias cancels out of the
    ratio); it differs where the particle volumes vary (contacts, shocks).  Taking rho_j from
    the previous step instead, as a history variable, freezes the density: in the continuum
    limit sum_j (m_j/rho_j_old) W_ij = rho/rho_old, so (14) returns rho_old — measured on Sod,
    L1(rho) = 9.4e-2 at 400 particles, against 1.9e-3 for (10).
    """

    def compute(self, ws: Workspace) -> None:
        pairs = ws.pairs
        ws.kernels.summation_density(
            ws.rho,
            ws.m,
            ws.h,
            ws.ghost_src,
            ws.n_real,
            ws.n_total,
            ws.kernel_id,
            ws.pair_h_id,
            pairs.i,
            pairs.j,
            pairs.w,
            pairs.count,
        )
        shepard_normalise(
            ws.rho,
            ws.m,
            ws.h,
            ws.ghost_src,
            ws.n_real,
            ws.n_total,
            ws.kernel_id,
            ws.pair_h_id,
            pairs.i,
            pairs.j,
            pairs.w,
            pairs.count,
            ws.scratch,
        )


class ContinuityDensity(DensityModel):
    """Density integrated by the continuity equation (13)/(20); starts from the exact state."""

    INTEGRATED = True

    def compute(self, ws: Workspace) -> None:
        copy_to_ghosts(ws.rho, ws.ghost_src, ws.n_real, ws.n_total)

    def rate(self, ws: Workspace) -> None:
        pairs = ws.pairs
        continuity_rate(ws.drho, ws.m, ws.v, ws.n_real, pairs.i, pairs.j, pairs.gw, pairs.count)


DENSITY_MODELS = {"summation": SummationDensity, "normalised": NormalisedDensity, "continuity": ContinuityDensity}
