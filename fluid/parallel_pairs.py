"""The reused neighbour search's pair list by chunks of ranks, in parallel (numba ``parallel``;
:mod:`fluid.parallel_kernels` says how the chunks split the work).

Each chunk's pairs are a contiguous run of the list, so where a chunk's run starts depends on how
many pairs the chunks before it have.  From stage to stage a chunk's count rarely changes
(docs/measurements/fluid.md, "Threads", has how often), so every chunk selects its pairs straight
into the run it had at the last stage, and computes their kernel values there, all in parallel;
the chunks from the first whose count changed on are then selected again into their new places
(in parallel).  The same pairs in the same order as the serial
:func:`fluid.verlet_kernels.pairs_from_kept_ranges`, with the same arithmetic, each pair written
once on most stages.  Selecting into scratch arrays and copying into place, or counting every
chunk's pairs first, would pass over the pairs twice on every stage, which the same section
measures as dearer.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .arrays import FloatArray, IntArray
from .verlet_kernels import (
    add_ghost_pairs,
    pair_kernel_values,
    ranges_in,
    select_real_pairs,
    select_real_pairs_in_index_order,
    spread_spans,
)


@njit(cache=True, parallel=True)
def pairs_from_kept_ranges(
    x: FloatArray,
    h: FloatArray,
    order: IntArray,
    in_index_order: bool,
    right_count: IntArray,
    left_count: IntArray,
    span: IntArray,
    end_ranks: IntArray,
    n_real: int,
    n_total: int,
    kernel_id: int,
    support: float,
    pair_h_id: int,
    chunk_ranks: IntArray,
    chunk_pairs: IntArray,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_w: FloatArray,
    pair_gw: FloatArray,
) -> tuple[bool, int]:
    """:func:`fluid.verlet_kernels.pairs_from_kept_ranges` by chunks (module docstring):
    ``(False, 0)`` if the kept ranges no longer hold, else ``(True, count)`` with ``count =
    -(needed)`` when the pair arrays are too short.  ``chunk_pairs`` holds where each chunk's
    pairs started at the last stage (all 0 after a search) and is set to where they start now."""
    n_chunks = chunk_ranks.size - 1
    capacity = pair_i.shape[0]
    counts = np.empty(n_chunks, dtype=np.int64)
    for c in prange(n_chunks):  # into last stage's runs, whose lengths bound the writes
        low, high = chunk_pairs[c], min(chunk_pairs[c + 1], capacity)
        counts[c] = select_chunk(
            x,
            h,
            order,
            in_index_order,
            right_count,
            left_count,
            span,
            n_real,
            support,
            pair_h_id,
            chunk_ranks[c],
            chunk_ranks[c + 1],
            pair_i[low:high],
            pair_j[low:high],
            pair_dx[low:high],
            pair_w[low:high],
        )
        if counts[c] == high - low:
            pair_kernel_values(kernel_id, counts[c], pair_dx[low:], pair_w[low:], pair_gw[low:])
    moved = n_chunks
    total = 0
    for c in range(n_chunks):
        if counts[c] < 0:
            return False, 0
        if moved == n_chunks and counts[c] != chunk_pairs[c + 1] - chunk_pairs[c]:
            moved = c
        if c >= moved:
            chunk_pairs[c] = total
        total += counts[c]
    chunk_pairs[n_chunks] = total
    if total > capacity:
        return True, -total
    for c in prange(moved, n_chunks):
        low, high = chunk_pairs[c], chunk_pairs[c] + counts[c]
        select_chunk(
            x,
            h,
            order,
            in_index_order,
            right_count,
            left_count,
            span,
            n_real,
            support,
            pair_h_id,
            chunk_ranks[c],
            chunk_ranks[c + 1],
            pair_i[low:high],
            pair_j[low:high],
            pair_dx[low:high],
            pair_w[low:high],
        )
        pair_kernel_values(kernel_id, counts[c], pair_dx[low:], pair_w[low:], pair_gw[low:])
    return True, add_ghost_pairs(
        x,
        h,
        order,
        end_ranks,
        n_real,
        n_total,
        kernel_id,
        support,
        pair_h_id,
        total,
        pair_i,
        pair_j,
        pair_dx,
        pair_w,
        pair_gw,
    )


@njit(cache=True)
def select_chunk(
    x: FloatArray,
    h: FloatArray,
    order: IntArray,
    in_index_order: bool,
    right_count: IntArray,
    left_count: IntArray,
    span: IntArray,
    n_real: int,
    support: float,
    pair_h_id: int,
    first: int,
    last: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_hij: FloatArray,
) -> int:
    """The selection of the ranks ``first .. last-1`` in either order into the pair arrays (at
    most as many as they hold): their number of pairs, or -1 when a kept range no longer holds."""
    if in_index_order:
        return select_real_pairs_in_index_order(
            x,
            h,
            right_count,
            left_count,
            span,
            n_real,
            support,
            pair_h_id,
            first,
            last,
            0,
            True,
            pair_i,
            pair_j,
            pair_dx,
            pair_hij,
        )
    return select_real_pairs(
        x,
        h,
        order,
        right_count,
        left_count,
        span,
        n_real,
        support,
        pair_h_id,
        first,
        last,
        0,
        True,
        pair_i,
        pair_j,
        pair_dx,
        pair_hij,
    )


@njit(cache=True, parallel=True)
def count_ranges(
    x: FloatArray,
    h: FloatArray,
    order: IntArray,
    n_real: int,
    reach_factor: float,
    right_count: IntArray,
    left_count: IntArray,
    span: IntArray,
    end_ranks: IntArray,
    n_chunks: int,
) -> int:
    """:func:`fluid.verlet_kernels.count_ranges` by ``n_chunks`` chunks of ranks: the ranges in
    parallel, then the spans widened by chunks wider than the longest left range in two colours
    (a chunk widens only its own and the previous chunk's ranks; a maximum, so the same spans)."""
    bounds = even_bounds(n_real, n_chunks)
    widest_left = np.zeros(n_chunks, dtype=np.int64)
    widest_right = np.zeros(n_chunks, dtype=np.int64)
    for c in prange(n_chunks):
        first, last = bounds[c], bounds[c + 1]
        ranges_in(x, h, order, n_real, reach_factor, right_count, left_count, span, first, last)
        widest_left[c] = left_count[first:last].max()
        widest_right[c] = right_count[first:last].max()
    left, right = widest_left.max(), widest_right.max()
    n_wide = max(1, min(n_chunks, n_real // (left + 1)))
    wide = even_bounds(n_real, n_wide)
    for colour in range(2):
        for cc in prange((n_wide - colour + 1) // 2):
            c = 2 * cc + colour
            spread_spans(span, left_count, wide[c], wide[c + 1])
    total = 0
    for a in prange(n_real):
        total += span[a]
    # as end_ranks_and_total, over the only ranks whose ranges can reach the first / last rank
    end_ranks[0] = 0
    for b in range(min(n_real, left + 1)):
        if b - left_count[b] <= 0:
            end_ranks[0] = b
    end_ranks[1] = n_real - 1
    for b in range(n_real - 1, max(0, n_real - 1 - right) - 1, -1):
        if b + right_count[b] >= n_real - 1:
            end_ranks[1] = b
    return total


@njit(cache=True)
def even_bounds(n: int, n_chunks: int) -> IntArray:
    """Bounds of ``n_chunks`` chunks of 0 .. n-1 as equal as integers allow."""
    bounds = np.empty(n_chunks + 1, dtype=np.int64)
    for c in range(n_chunks + 1):
        bounds[c] = n * c // n_chunks
    return bounds
