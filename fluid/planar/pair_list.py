"""The planar pair list, reused from stage to stage while its candidates hold (a Verlet list).

Why: the cell-list search (:mod:`fluid.planar.search`) costs several times the kernel values of
the pairs it finds (its scan of neighbouring cells is dominated by branches), yet the particles
move a small fraction of h per step.

What is kept: the candidate pairs of the real particles within ``skin`` times the kernel's
support radius of the larger h, and the positions and h at that search.  Every stage checks that
no pair outside the candidates can have come within support: a pair (i, j) left out had
r0 >= skin * support * h0_owner, the larger of h0_i, h0_j; since then each particle k moved by
d_k and its h grew by at most the factor G = max_k h_k / h0_k, and every pair rule gives
h_ij <= max(h_i, h_j) <= G h0_owner; so the candidates hold while, for every particle,

    2 d_k <= (skin - G) * support * h0_k,

or, with each particle's own growth instead of the largest (r >= r0 - d_i - d_j, and
max(h_i, h_j) - h0_owner <= the larger of h_i - h0_i, h_j - h0_j), while for every particle

    2 (d_k + support * max(0, h_k - h0_k)) <= (skin - 1) * support * h0_k

(a few expanding particles at a free edge then leave the rest their margin), and the search is
redone when neither holds.  ``skin`` only sets how often that happens, never which pairs are
found: the candidates are filtered exactly (r < support * h_ij) at every stage.
(In a periodic direction the skin shrinks, not below 1, where the search radius would reach
half the period.)

Ghost pairs (real particle i, mirror ghost g of source s) need no search: reflection across a
wall moves a point of the gas side away from every other point of it, |x_i - M x_s| >= |x_i -
x_s| (and so does the point reflection of a corner ghost), so every interacting ghost pair comes
from a real pair within support, a candidate, or from i's own mirror.  Ghosts are made anew
every stage; their pairs are found from the candidates of the ghosts' sources (each particle's
candidates are listed once per search).

With threads (``chunks`` > 1) the search cuts the candidates into bands of rows of cells
(:func:`fluid.planar.search.candidate_pairs`) across the longer side of the gas, and the filter
runs by bands (:mod:`fluid.planar.threads`): the same pairs, in the bands' order.

Pair arrays: ``i``, ``j`` (a ghost, index >= ``n_real``, is always ``j``), ``dx``, ``dy`` =
x_i - x_j (minimum image), ``w`` = W_ij and ``f`` = (dW/dr)/r, so that grad_i W_ij = f x_ij; all
with the pair smoothing length h_ij.  The order follows the candidates, so the saved state
holds them (:meth:`PlanarPairList.state`): a restored run repeats bit for bit.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

import numpy as np

from ..arrays import FloatArray, Int32Array, IntArray
from .pair_filter import INDEX, candidates_by_particle, candidates_hold, filter_pairs, ghost_candidates
from .search import CELL_FACTOR, PERIOD_TOO_SHORT, candidate_pairs
from .threads import filter_pairs as threaded_filter

#: candidates within this many support radii: the search then runs every other step or so.
#: Measured (CPU time, best of 3): Noh's implosion at 100 x 100 with its scheme 3.49, 3.27,
#: 3.60 s and a Sod channel of 200 x 24 to t = 0.1 1.44, 1.41, 1.62 s at skins 1.2, 1.3, 1.4
DEFAULT_SKIN = 1.3


#: no candidates by particle (no ghosts)
_NO_LISTS = (np.zeros(1, dtype=np.int64), np.zeros(0, dtype=INDEX))


def _pair_arrays(size: int) -> tuple[Any, ...]:
    """Empty ``i, j, dx, dy, w, f`` arrays (:attr:`PlanarPairList.ARRAYS`) of ``size`` pairs."""
    return tuple(np.empty(size, dtype=INDEX if name in "ij" else float) for name in PlanarPairList.ARRAYS)


def _extent(coord: FloatArray, n: int, period: float) -> float:
    """The extent of the particles along an axis (the period, where periodic)."""
    return period if period > 0.0 else float(np.ptp(coord[:n]))


class PlanarPairList:
    """Pair arrays of the current state and the candidates they are filtered from."""

    ARRAYS = ("i", "j", "dx", "dy", "w", "f")
    # per pair: the particles, x_i - x_j, W_ij and (dW/dr)/r (module docstring)
    i: Int32Array
    j: Int32Array
    dx: FloatArray
    dy: FloatArray
    w: FloatArray
    f: FloatArray

    def __init__(
        self,
        n_real: int,
        capacity: int,
        skin: float = DEFAULT_SKIN,
        cell_factor: float = CELL_FACTOR,
        chunks: int = 1,
    ) -> None:
        self.skin, self.cell_factor = skin, cell_factor
        self._allocate(max(int(capacity), 16))
        self.cand_i = np.empty(max(int(skin * skin * capacity), 16), dtype=INDEX)
        self.cand_j = np.empty_like(self.cand_i)
        self.n_cand = 0
        # bands of candidates for threads (fluid.planar.threads): at most ``chunks`` of them
        self.threaded = chunks > 1
        self.chunk_cands = np.zeros(max(chunks, 1) + 1, dtype=np.int64)
        self.chunk_pairs = np.zeros_like(self.chunk_cands)
        self.n_chunks = 1
        self.scratch = _pair_arrays(0)  # the threaded filter's, as long as the candidates
        # each particle's candidates (for the ghosts' pairs), made after a search when needed
        self._by_particle: tuple[IntArray, Int32Array] | None = None
        self.x0, self.y0, self.h0 = np.empty(n_real), np.empty(n_real), np.empty(n_real)
        self.valid = False
        self.search_skin = skin
        self.count = 0
        self.searches = 0

    def _allocate(self, capacity: int) -> None:
        for name, values in zip(self.ARRAYS, _pair_arrays(capacity)):
            setattr(self, name, values)

    def _search(
        self,
        x: FloatArray,
        y: FloatArray,
        h: FloatArray,
        n_real: int,
        support: float,
        low: FloatArray,
        period: FloatArray,
    ) -> int:
        # the skin shrinks where the search radius would reach half a period (not below 1)
        skin = self.skin
        periods = period[period > 0.0]
        if periods.size:
            skin = min(skin, 0.999 * periods.min() / (2.0 * support * h[:n_real].max()))
            if skin < 1.0:
                return PERIOD_TOO_SHORT
        coords = (x, y, low, period)
        if self.threaded and _extent(x, n_real, period[0]) > _extent(y, n_real, period[1]):
            coords = (y, x, low[::-1].copy(), period[::-1].copy())  # bands across the longer side
        first, second, first_low, first_period = coords
        chunks = self.chunk_cands if self.threaded else self.chunk_cands[:2]
        for _ in range(2):  # again with arrays of the size the first search asked for
            n, self.n_chunks = candidate_pairs(
                first, second, h, n_real, skin * support, first_low, first_period, self.cell_factor,
                4 * n_real + 16, self.cand_i, self.cand_j, chunks,
            )  # fmt: skip
            if n >= PERIOD_TOO_SHORT:
                break
            self.cand_i = np.empty(int(math.ceil(1.25 * -n)), dtype=INDEX)
            self.cand_j = np.empty_like(self.cand_i)
        if n == PERIOD_TOO_SHORT:
            return n
        self.search_skin = skin
        self.n_cand = n
        self._by_particle = None
        self.x0[:], self.y0[:], self.h0[:] = x[:n_real], y[:n_real], h[:n_real]
        self.valid = True
        self.searches += 1
        return n

    def build(
        self,
        x: FloatArray,
        y: FloatArray,
        h: FloatArray,
        n_total: int,
        n_real: int,
        ghost_src: IntArray,
        kernel_id: int,
        support: float,
        pair_h_id: int,
        low: FloatArray,
        period: FloatArray,
    ) -> int:
        """The pairs of the current state (searching again when the candidates may not hold);
        returns their number or :data:`PERIOD_TOO_SHORT`."""
        if not (
            self.valid
            and candidates_hold(x, y, h, n_real, self.x0, self.y0, self.h0, self.search_skin, support, period)
        ):
            if self._search(x, y, h, n_real, support, low, period) == PERIOD_TOO_SHORT:
                return PERIOD_TOO_SHORT
        if n_total > n_real and self._by_particle is None:
            self._by_particle = candidates_by_particle(n_real, self.n_cand, self.cand_i, self.cand_j)
        start, index = self._by_particle if self._by_particle is not None else _NO_LISTS
        more_i, more_j = ghost_candidates(n_real, n_total - n_real, ghost_src, self.cand_i, self.cand_j, start, index)
        args = (
            x,
            y,
            h,
            kernel_id,
            support,
            pair_h_id,
            period,
            self.n_cand,
            self.cand_i,
            self.cand_j,
            more_i.size,
            more_i,
            more_j,
        )
        n = self._filter(args)
        if n < 0:
            self._allocate(int(math.ceil(1.25 * -n)))
            n = self._filter(args)
        self.count = n
        return n

    def _filter(self, args: tuple[Any, ...]) -> int:
        if not self.threaded:
            serial: Callable[..., int] = filter_pairs
            return serial(*args, self.i, self.j, self.dx, self.dy, self.w, self.f)
        x, y, h, kernel_id, support, pair_h_id, period, _, cand_i, cand_j, n_more, more_i, more_j = args
        if self.scratch[0].size < self.n_cand:
            self.scratch = _pair_arrays(self.cand_i.size)
        return threaded_filter(
            x, y, h, kernel_id, support, pair_h_id, period, self.chunk_cands, self.n_chunks, cand_i, cand_j, n_more,
            more_i, more_j, self.i, self.j, self.dx, self.dy, self.w, self.f, self.chunk_pairs, *self.scratch,
        )  # fmt: skip

    def state(self) -> dict[str, Any]:
        """Copies of the candidates and their reference (a saved state holds them)."""
        return {
            "valid": self.valid,
            "n_cand": self.n_cand,
            "search_skin": self.search_skin,
            "cand_i": self.cand_i[: self.n_cand].copy(),
            "cand_j": self.cand_j[: self.n_cand].copy(),
            "x0": self.x0.copy(),
            "y0": self.y0.copy(),
            "h0": self.h0.copy(),
            "chunk_cands": self.chunk_cands[: self.n_chunks + 1].copy(),
        }

    def set_state(self, state: Mapping[str, Any]) -> None:
        n = state["n_cand"]
        if n > self.cand_i.size:
            self.cand_i = np.empty(n, dtype=INDEX)
            self.cand_j = np.empty_like(self.cand_i)
        self.cand_i[:n], self.cand_j[:n] = state["cand_i"], state["cand_j"]
        self.n_cand, self.valid, self.search_skin = n, state["valid"], state["search_skin"]
        self.x0[:], self.y0[:], self.h0[:] = state["x0"], state["y0"], state["h0"]
        chunks = state["chunk_cands"]
        if chunks.size > self.chunk_cands.size:
            raise ValueError(
                f"a state with {chunks.size - 1} bands of candidates: this pair list holds at most "
                f"{self.chunk_cands.size - 1} (a state of a solver with as many threads)"
            )
        self.n_chunks = chunks.size - 1
        self.chunk_cands[: chunks.size] = chunks
        self._by_particle = None
