"""Neighbour search reused from stage to stage while the neighbourhoods hold (1D Verlet list).

Why: the full cell-list search (:func:`fluid.neighbour_kernels.build_pairs`, a sort and a walk
of every particle's neighbours) took half of a right-hand-side evaluation, yet in 1D the
particles keep their order along the tube and, with h following the density (24), keep the same
neighbours for many steps.

What is kept from the last search: the real particles' order along x (by (x, index)); for each
rank a, how many neighbours on each side lie within ``skin`` times its support radius
``support * h``; and its candidate span, the rank pairs (a, b > a) up to the farthest of these.
Each stage checks *exactly*, at the current x and h, that (i) the order still holds and (ii) on
each side, the first neighbour past the counted ones is outside the particle's current support
radius.  Then every pair within support is a candidate: every pair rule gives
h_ij <= max(h_i, h_j), so a pair within support lies within the support radius of one of its two
particles, and (ii) says those neighbours are all counted.  The candidates are then filtered
exactly (r < support * h_ij) and their kernel values computed, in the same pass over the ranks
as the check.  If the check fails, the search is redone.  ``skin`` only sets how often that
happens, never which pairs are found.

The list has :class:`fluid.neighbours.PairList`'s layout (``i < j``; a ghost is always ``j``;
no ghost-ghost pairs) in a canonical order: real pairs by the rank of the left particle, then of
the right one; then the ghost pairs by ghost index, then rank.  It is a function of the current
x and h alone, so results do not depend on when the last search happened, and a restored state
repeats bit for bit.  Ghosts are made anew every stage, so their pairs are searched every stage,
among the few real particles that can reach them
(:func:`fluid.verlet_kernels.add_ghost_pairs`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import compiled
from .arrays import FloatArray
from .neighbours import PairList
from .relocated import forward

# Neighbour ranges counted up to this many support radii.  Measured on Sod at 3204 particles to
# t = 0.15 (4181 steps): skin 1.1 searches every 22 steps with 1.33 candidates per pair, 1.3
# every 600 steps with 1.66, 1.6 every 1400 steps with 2.02.  A search costs about half a
# stage's pair list, each candidate ~1 ns: 1.1 is the cheapest (~2 ns per particle and stage
# less than 1.3).
DEFAULT_SKIN = 1.1


def __getattr__(name: str) -> Any:
    """The compiled functions of the reused search live in :mod:`fluid.verlet_kernels`."""
    return forward(__name__, "verlet_kernels", name)


class VerletPairList(PairList):
    """Pair list (:class:`fluid.neighbours.PairList`'s arrays) that skips the search while the
    kept neighbour ranges still cover every pair within support (module docstring).

    Parameters
    ----------
    n_real : int
        Number of real particles (fixed for the solver's life).
    capacity : int
        Initial pair capacity; grown to 1.25x what is needed.
    skin : float
        Neighbour ranges are counted up to ``skin`` support radii (> 1).
    threads : int
        With more than one, the pairs are selected by chunks of consecutive ranks in parallel
        (:mod:`fluid.parallel_pairs`): the same list; ``chunk_ranks`` (set at each search:
        every chunk wider than the longest span) and ``chunk_pairs`` (where each chunk's pairs
        start, set at each stage) let the pair kernels split it among the threads.
    """

    def __init__(self, n_real: int, capacity: int, skin: float = DEFAULT_SKIN, threads: int = 1) -> None:
        if not skin > 1.0:
            raise ValueError(f"skin = {skin!r}: allowed is a number > 1")
        self.skin = float(skin)
        self.threads = threads
        self.chunk_ranks = np.array([0, n_real], dtype=np.int64)
        self.chunk_pairs = np.zeros(2, dtype=np.int64)
        self.order = np.arange(n_real, dtype=np.int64)
        self.in_index_order = True
        self.right_count = np.zeros(n_real, dtype=np.int64)
        self.left_count = np.zeros(n_real, dtype=np.int64)
        self.span = np.zeros(n_real, dtype=np.int64)
        self.end_ranks = np.zeros(2, dtype=np.int64)
        self.n_cand = 0
        self.searches = 0  # full searches so far (reuse statistics; results do not depend on it)
        self._kept = False
        super().__init__(capacity)

    @property
    def kept(self) -> bool:
        """Whether there are kept ranges to check (there are after the first search)."""
        return self._kept

    def _allocate(self, capacity: int) -> None:
        super()._allocate(capacity)
        # energy coefficients of each pair, written by the rate kernels (fluid.conservative_step)
        self.ea = np.empty(capacity)
        self.eb = np.empty(capacity)

    def _search(self, x: FloatArray, h: FloatArray, n_real: int, support: float) -> None:
        hmin = float(h[:n_real].min())
        self.order[:] = compiled.sort_by_position(x, n_real, support * hmin)
        self.in_index_order = bool(np.array_equal(self.order, np.arange(n_real)))
        ranges = (x, h, self.order, n_real, self.skin * support, self.right_count, self.left_count, self.span)
        if self.threads > 1:
            from .parallel import CHUNKS_PER_THREAD  # noqa: PLC0415 - imports numba
            from .parallel_pairs import count_ranges  # noqa: PLC0415

            self.n_cand = count_ranges(*ranges, self.end_ranks, min(CHUNKS_PER_THREAD * self.threads, n_real))
        else:
            self.n_cand = compiled.count_ranges(*ranges, self.end_ranks)
        self.searches += 1
        self._kept = True
        if self.threads > 1:
            from .parallel import chunk_count  # noqa: PLC0415 - imports numba

            n_chunks = chunk_count(n_real, self.threads, int(self.span.max()))
            self.chunk_ranks = np.linspace(0, n_real, n_chunks + 1).astype(np.int64)
            self.chunk_pairs = np.zeros(n_chunks + 1, dtype=np.int64)

    def _pairs(
        self, x: FloatArray, h: FloatArray, n_total: int, n_real: int, kernel_id: int, support: float, pair_h_id: int
    ) -> tuple[bool, int]:
        if self.threads > 1:
            from .parallel_pairs import pairs_from_kept_ranges  # noqa: PLC0415 - numba

            return pairs_from_kept_ranges(
                x,
                h,
                self.order,
                self.in_index_order,
                self.right_count,
                self.left_count,
                self.span,
                self.end_ranks,
                n_real,
                n_total,
                kernel_id,
                support,
                pair_h_id,
                self.chunk_ranks,
                self.chunk_pairs,
                self.i,
                self.j,
                self.dx,
                self.w,
                self.gw,
            )
        return compiled.pairs_from_kept_ranges(
            x,
            h,
            self.order,
            self.in_index_order,
            self.right_count,
            self.left_count,
            self.span,
            self.end_ranks,
            n_real,
            n_total,
            kernel_id,
            support,
            pair_h_id,
            self.i,
            self.j,
            self.dx,
            self.w,
            self.gw,
        )

    def build(
        self, x: FloatArray, h: FloatArray, n_total: int, n_real: int, kernel_id: int, support: float, pair_h_id: int
    ) -> int:
        """Pairs within support of the first ``n_total`` particles (reals first); their number."""
        args = (x, h, n_total, n_real, kernel_id, support, pair_h_id)
        held, n = self._pairs(*args) if self._kept else (False, 0)
        if not held:
            self._search(x, h, n_real, support)
            held, n = self._pairs(*args)
            if not held:  # a search counts ranges of at least the support radius
                raise RuntimeError("neighbour ranges do not hold right after a search")
        while n < 0:  # at most twice: real pairs, then ghost pairs
            self._allocate(int(math.ceil(1.25 * -n)))
            held, n = self._pairs(*args)
        self.count = n
        return n
