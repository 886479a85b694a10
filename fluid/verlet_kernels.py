"""Compiled kernels of the neighbour search reused from stage to stage (:mod:`fluid.verlet_list`
explains the kept ranges and the checks)."""

from __future__ import annotations

from numba import njit

from .arrays import FloatArray, IntArray
from .kernels import GAUSSIAN_ID, GAUSSIAN_SUPPORT, WIDE_GAUSSIAN_ID, WIDE_GAUSSIAN_SUPPORT
from .neighbour_kernels import gaussian_pair, pair_kernel, pair_smoothing_length


@njit(cache=True)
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
) -> int:
    """Neighbours of each rank within ``reach_factor * h_i`` on each side (contiguous ranks),
    the candidate span of each rank (a+1 .. a+span_a covers a's own right range and every b
    whose left range reaches a) and the end ranks of :func:`add_ghost_pairs`.  Returns the
    number of candidate pairs.
    """
    ranges_in(x, h, order, n_real, reach_factor, right_count, left_count, span, 0, n_real)
    spread_spans(span, left_count, 0, n_real)
    return end_ranks_and_total(right_count, left_count, span, n_real, end_ranks)


@njit(cache=True)
def end_ranks_and_total(
    right_count: IntArray, left_count: IntArray, span: IntArray, n_real: int, end_ranks: IntArray
) -> int:
    """:func:`count_ranges`' end ranks, and the number of candidate pairs (the sum of the spans)."""
    # the ranks whose ranges reach the first / the last rank (see add_ghost_pairs)
    end_ranks[0] = 0
    end_ranks[1] = n_real - 1
    for b in range(n_real):
        if b - left_count[b] <= 0:
            end_ranks[0] = b
        if b + right_count[b] >= n_real - 1:
            end_ranks[1] = min(end_ranks[1], b)
    total = 0
    for a in range(n_real):
        total += span[a]
    return total


@njit(cache=True)
def ranges_in(
    x: FloatArray,
    h: FloatArray,
    order: IntArray,
    n_real: int,
    reach_factor: float,
    right_count: IntArray,
    left_count: IntArray,
    span: IntArray,
    first: int,
    last: int,
) -> None:
    """:func:`count_ranges`' neighbour counts of the ranks ``first .. last-1``, and their own
    right range as the start of their span."""
    for a in range(first, last):
        i = order[a]
        reach = reach_factor * h[i]
        b = a + 1
        while b < n_real and x[order[b]] - x[i] < reach:
            b += 1
        right_count[a] = b - a - 1
        span[a] = b - a - 1
        b = a - 1
        while b >= 0 and x[i] - x[order[b]] < reach:
            b -= 1
        left_count[a] = a - b - 1


@njit(cache=True)
def spread_spans(span: IntArray, left_count: IntArray, first: int, last: int) -> None:
    """Widen the span of every rank that the left range of a rank ``first .. last-1`` reaches."""
    for b in range(first, last):
        for a in range(b - left_count[b], b):
            span[a] = max(span[a], b - a)


@njit(cache=True)
def select_real_pairs(
    x: FloatArray,
    h: FloatArray,
    order: IntArray,
    right_count: IntArray,
    left_count: IntArray,
    span: IntArray,
    n_real: int,
    support: float,
    pair_h_id: int,
    first: int,
    last: int,
    offset: int,
    write: bool,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_hij: FloatArray,
) -> int:
    """Check (i) and (ii) of :mod:`fluid.verlet_list` and select the candidates within support of
    the ranks ``first .. last-1``, in one pass; with ``write``, into the arrays from ``offset``.

    Returns -1 as soon as a check fails (a search is needed), else the number of pairs of these
    ranks; if the arrays are too short, only the count is valid (grow them and call again).
    """
    capacity = pair_i.shape[0]
    count = offset
    for a in range(first, last):
        i = order[a]
        xi = x[i]
        hi = h[i]
        if a + 1 < n_real:
            k = order[a + 1]
            if xi > x[k] or (xi == x[k] and i > k):
                return -1
        reach = support * hi
        b = a + right_count[a] + 1
        if b < n_real and x[order[b]] - xi < reach:
            return -1
        b = a - left_count[a] - 1
        if b >= 0 and xi - x[order[b]] < reach:
            return -1
        for b in range(a + 1, a + span[a] + 1):
            j = order[b]
            dx = xi - x[j]
            hij = pair_smoothing_length(pair_h_id, hi, h[j])
            if abs(dx) >= support * hij:
                continue
            if write and count < capacity:
                if i < j:
                    pair_i[count] = i
                    pair_j[count] = j
                    pair_dx[count] = dx
                else:
                    pair_i[count] = j
                    pair_j[count] = i
                    pair_dx[count] = -dx
                pair_hij[count] = hij
            count += 1
    return count - offset


@njit(cache=True)
def select_real_pairs_in_index_order(
    x: FloatArray,
    h: FloatArray,
    right_count: IntArray,
    left_count: IntArray,
    span: IntArray,
    n_real: int,
    support: float,
    pair_h_id: int,
    first: int,
    last: int,
    offset: int,
    write: bool,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_hij: FloatArray,
) -> int:
    """:func:`select_real_pairs` when the order is the identity (rank = index), the usual case
    in 1D: the particles are placed in index order and do not overtake each other.  The same
    pairs in the same order, without the order lookups (measured 10 % faster).
    """
    capacity = pair_i.shape[0]
    count = offset
    for i in range(first, last):
        xi = x[i]
        hi = h[i]
        if i + 1 < n_real and xi > x[i + 1]:  # equal x keep the order: i < i + 1
            return -1
        reach = support * hi
        b = i + right_count[i] + 1
        if b < n_real and x[b] - xi < reach:
            return -1
        b = i - left_count[i] - 1
        if b >= 0 and xi - x[b] < reach:
            return -1
        for j in range(i + 1, i + span[i] + 1):
            dx = xi - x[j]
            hij = pair_smoothing_length(pair_h_id, hi, h[j])
            if abs(dx) >= support * hij:
                continue
            if write and count < capacity:
                pair_i[count] = i
                pair_j[count] = j
                pair_dx[count] = dx
                pair_hij[count] = hij
            count += 1
    return count - offset


@njit(cache=True)
def pair_kernel_values(
    kernel_id: int, n_pairs: int, pair_dx: FloatArray, pair_w: FloatArray, pair_gw: FloatArray
) -> None:
    """W and dW/dx_i of the selected pairs, whose h_ij the selection left in ``pair_w``.

    A loop of its own, without the selection's branches, so that successive kernel evaluations
    overlap (measured 7 % faster at 3204 particles), and the Gaussian's vectorises.
    """
    dx, w, gw = pair_dx[:n_pairs], pair_w[:n_pairs], pair_gw[:n_pairs]
    if kernel_id == GAUSSIAN_ID or kernel_id == WIDE_GAUSSIAN_ID:  # its own loop: it vectorises
        support = WIDE_GAUSSIAN_SUPPORT if kernel_id == WIDE_GAUSSIAN_ID else GAUSSIAN_SUPPORT
        for k in range(n_pairs):
            w[k], gw[k] = gaussian_pair(dx[k], w[k], support)
    else:
        for k in range(n_pairs):
            w[k], gw[k] = pair_kernel(kernel_id, dx[k], w[k])


@njit(cache=True, error_model="numpy")
def kernel_values_of(kernel_id: int, dx: FloatArray, hij: FloatArray, w: FloatArray, gw: FloatArray) -> None:
    """W and dW/dx_i of the pairs at ``dx`` with smoothing lengths ``hij`` into ``w``, ``gw``:
    :func:`pair_kernel_values` out of place, on equal-length views (views from 0, not ranges: a
    loop from a variable start measured 6x slower, not vectorised; and in place, where ``hij`` is
    ``w``, the compiler's overlap check keeps the loop scalar)."""
    if kernel_id == GAUSSIAN_ID or kernel_id == WIDE_GAUSSIAN_ID:
        support = WIDE_GAUSSIAN_SUPPORT if kernel_id == WIDE_GAUSSIAN_ID else GAUSSIAN_SUPPORT
        for k in range(dx.size):
            w[k], gw[k] = gaussian_pair(dx[k], hij[k], support)
    else:
        for k in range(dx.size):
            w[k], gw[k] = pair_kernel(kernel_id, dx[k], hij[k])


@njit(cache=True)
def first_rank_above(x: FloatArray, order: IntArray, n_real: int, value: float) -> int:
    """Smallest rank whose x exceeds ``value`` (n_real if none): a binary search."""
    lo = 0
    hi = n_real
    while lo < hi:
        mid = (lo + hi) // 2
        if x[order[mid]] > value:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(cache=True)
def add_ghost_pairs(
    x: FloatArray,
    h: FloatArray,
    order: IntArray,
    end_ranks: IntArray,
    n_real: int,
    n_total: int,
    kernel_id: int,
    support: float,
    pair_h_id: int,
    count: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_w: FloatArray,
    pair_gw: FloatArray,
) -> int:
    """Append the pairs of each ghost with the real particles within support, by rank.

    A pair is within support * h_ij <= support * max(h_ghost, h_real), so a real particle pairs
    with a ghost only if the ghost is within the support radius of one of them.  For a ghost
    left of every real particle, a real particle whose radius reaches it reaches rank 0 too,
    so by check (ii) it is one of the ranks 0 .. ``end_ranks[0]`` whose left range reaches rank
    0; likewise on the right (ranks ``end_ranks[1]`` .. n-1).  So a wall's ghosts look at those
    few ranks and at the ranks within their own radius; a ghost among the real particles looks
    at the window support * max(h_ghost, max h_real).  Returns the new pair count, or
    ``-(needed)``.
    """
    if n_total == n_real:
        return count
    capacity = pair_i.shape[0]
    x_first = x[order[0]]
    x_last = x[order[n_real - 1]]
    h_real_max = -1.0  # computed only if a ghost is among the real particles
    for g in range(n_real, n_total):
        xg = x[g]
        own = support * h[g]
        if xg <= x_first:
            lo = 0
            near = end_ranks[0]
        elif xg >= x_last:
            lo = min(end_ranks[1], first_rank_above(x, order, n_real, xg - own))
            near = n_real
        else:
            if h_real_max < 0.0:
                for i in range(n_real):
                    h_real_max = max(h_real_max, h[i])
            own = support * max(h[g], h_real_max)
            lo = first_rank_above(x, order, n_real, xg - own)
            near = -1
        for a in range(lo, n_real):
            i = order[a]
            dx = x[i] - xg
            if dx >= own and a > near:
                break
            hij = pair_smoothing_length(pair_h_id, h[i], h[g])
            if abs(dx) >= support * hij:
                continue
            if count < capacity:
                pair_i[count] = i
                pair_j[count] = g
                pair_dx[count] = dx
                pair_w[count], pair_gw[count] = pair_kernel(kernel_id, dx, hij)
            count += 1
    return count if count <= capacity else -count


@njit(cache=True)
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
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_w: FloatArray,
    pair_gw: FloatArray,
) -> tuple[bool, int]:
    """A stage's whole pair list in one compiled call (each call costs ~1 us of dispatch).

    Returns ``(False, 0)`` if the kept ranges no longer hold (a search is needed), else
    ``(True, count)`` with ``count = -(needed)`` when the pair arrays are too short.
    """
    if in_index_order:
        n = select_real_pairs_in_index_order(
            x,
            h,
            right_count,
            left_count,
            span,
            n_real,
            support,
            pair_h_id,
            0,
            n_real,
            0,
            True,
            pair_i,
            pair_j,
            pair_dx,
            pair_w,
        )
    else:
        n = select_real_pairs(
            x,
            h,
            order,
            right_count,
            left_count,
            span,
            n_real,
            support,
            pair_h_id,
            0,
            n_real,
            0,
            True,
            pair_i,
            pair_j,
            pair_dx,
            pair_w,
        )
    if n < 0:
        return False, 0
    if n > pair_i.shape[0]:
        return True, -n
    pair_kernel_values(kernel_id, n, pair_dx, pair_w, pair_gw)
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
        n,
        pair_i,
        pair_j,
        pair_dx,
        pair_w,
        pair_gw,
    )
