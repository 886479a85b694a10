"""Cell-list neighbour search producing a half pair list with the kernel precomputed.

The auxiliary Cartesian grid of §3 ("Searching for the neighbour particles") orders the
particles along the tube by a counting sort (O(N)); each particle then walks its neighbours in
that order (see :func:`fluid.neighbour_kernels.build_pairs`).  The pair list stores, per pair,
the indices ``i < j`` in "real first" order (a ghost, index >= ``n_real``, is always ``j``), ``x_ij = x_i - x_j``,
``W_ij`` and ``dW_ij/dx_i`` (eq. 9 in 1D), all evaluated with the pair smoothing length ``h_ij``.
Ghost–ghost pairs are never formed: ghosts only serve as neighbours of real particles.

The solver is one-dimensional, so the grid is a line of cells; the kernel itself is
dimension-generic (:mod:`fluid.kernels`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .arrays import FloatArray
from .relocated import forward

ARITHMETIC_ID = 0
EQ25_ID = 1
HARMONIC_ID = 2


def __getattr__(name: str) -> Any:
    """The compiled search functions live in :mod:`fluid.neighbour_kernels` (which imports
    this module's constants: :mod:`fluid.compiled` is imported here, not at the top)."""
    return forward(__name__, "neighbour_kernels", name)


class PairList:
    """Growable pair arrays reused from stage to stage (no allocation in the steady state)."""

    def __init__(self, capacity: int) -> None:
        self._allocate(max(int(capacity), 16))
        self.count = 0

    def _allocate(self, capacity: int) -> None:
        self.i = np.empty(capacity, dtype=np.int64)
        self.j = np.empty(capacity, dtype=np.int64)
        self.dx = np.empty(capacity)
        self.w = np.empty(capacity)
        self.gw = np.empty(capacity)

    def build(
        self, x: FloatArray, h: FloatArray, n_total: int, n_real: int, kernel_id: int, support: float, pair_h_id: int
    ) -> int:
        """Run the full search (``build_pairs``), growing the arrays when they are too small."""
        from .compiled import build_pairs  # noqa: PLC0415 - see __getattr__

        n = build_pairs(x, h, n_total, n_real, kernel_id, support, pair_h_id, self.i, self.j, self.dx, self.w, self.gw)
        if n < 0:
            self._allocate(int(math.ceil(1.25 * -n)))
            n = build_pairs(
                x, h, n_total, n_real, kernel_id, support, pair_h_id, self.i, self.j, self.dx, self.w, self.gw
            )
        self.count = n
        return n
