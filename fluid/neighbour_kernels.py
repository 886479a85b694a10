"""Compiled neighbour search: the pair smoothing length and pair kernel, and the full cell-list
search (:mod:`fluid.neighbours`); the search reused from stage to stage is in
:mod:`fluid.verlet_kernels`."""

from __future__ import annotations

import numpy as np
from numba import njit

from .arrays import FloatArray, IntArray
from .kernel_functions import GAUSSIAN_UNIT_NORM, exp_negative, kernel_w_dw
from .kernels import GAUSSIAN_ID, GAUSSIAN_SUPPORT, WIDE_GAUSSIAN_ID, WIDE_GAUSSIAN_SUPPORT
from .neighbours import ARITHMETIC_ID, EQ25_ID


@njit(cache=True)
def pair_smoothing_length(pair_h_id: int, hi: float, hj: float) -> float:
    """h_ij by (19) (arithmetic mean), (25) as written (h_i h_j/(h_i+h_j)) or the harmonic mean."""
    if pair_h_id == ARITHMETIC_ID:
        return 0.5 * (hi + hj)
    if pair_h_id == EQ25_ID:
        return hi * hj / (hi + hj)
    return 2.0 * hi * hj / (hi + hj)


@njit(cache=True, error_model="numpy")
def pair_kernel(kernel_id: int, dx: float, hij: float) -> tuple[float, float]:
    """W_ij and dW_ij/dx_i (eq. 9 in 1D) of a pair at x_ij = ``dx`` with smoothing length h_ij.

    Evaluated as the unit kernel, W(r, h) = W(r/h, 1)/h and dW/dr = W'(r/h, 1)/h^2 (every kernel
    is f(r/h)/h in 1D), and dW/dx_i = dW/dr sign(x_ij): one division per pair instead of four,
    18 % less time for the kernel loop; equal to ``kernel_w_dw(kernel_id, r, hij, 1)`` up to
    round-off.  Zero gradient for coincident particles.  The Gaussian's exponential is
    :func:`fluid.kernel_functions.exp_negative`, which lets a loop of pairs vectorise.
    """
    if kernel_id == GAUSSIAN_ID:
        return gaussian_pair(dx, hij, GAUSSIAN_SUPPORT)
    if kernel_id == WIDE_GAUSSIAN_ID:
        return gaussian_pair(dx, hij, WIDE_GAUSSIAN_SUPPORT)
    inv_h = 1.0 / hij
    w, dw = kernel_w_dw(kernel_id, abs(dx) * inv_h, 1.0, 1)
    dw *= inv_h * inv_h
    if dx > 0.0:
        return w * inv_h, dw
    if dx < 0.0:
        return w * inv_h, -dw
    return w * inv_h, 0.0


@njit(cache=True, error_model="numpy")
def gaussian_pair(dx: float, hij: float, support: float) -> tuple[float, float]:
    """:func:`pair_kernel` of a Gaussian truncated at ``support`` h, branch-free (selects) so that
    a loop of it vectorises."""
    inv_h = 1.0 / hij
    q = abs(dx) * inv_h
    w = GAUSSIAN_UNIT_NORM * exp_negative(q * q) if q < support else 0.0
    dw = -2.0 * q * w * (inv_h * inv_h)
    gw = dw if dx > 0.0 else -dw if dx < 0.0 else 0.0
    return w * inv_h, gw


@njit(cache=True)
def sort_by_position(x: FloatArray, n_total: int, cell: float) -> IntArray:
    """Permutation sorting x: counting sort into cells of size ``cell`` (O(N)), then an
    insertion sort that only has to reorder particles within a cell."""
    xmin = x[0]
    xmax = x[0]
    for k in range(1, n_total):
        xmin = min(xmin, x[k])
        xmax = max(xmax, x[k])
    n_cells = min(int((xmax - xmin) / cell) + 1, 4 * n_total + 1)
    scale = n_cells / (xmax - xmin) if xmax > xmin else 0.0
    cell_start = np.zeros(n_cells + 1, dtype=np.int64)
    cell_of = np.empty(n_total, dtype=np.int64)
    for k in range(n_total):
        c = min(int((x[k] - xmin) * scale), n_cells - 1)
        cell_of[k] = c
        cell_start[c + 1] += 1
    for c in range(n_cells):
        cell_start[c + 1] += cell_start[c]
    order = np.empty(n_total, dtype=np.int64)
    for k in range(n_total):
        c = cell_of[k]
        order[cell_start[c]] = k
        cell_start[c] += 1
    for a in range(1, n_total):
        k = order[a]
        xk = x[k]
        b = a - 1
        while b >= 0 and x[order[b]] > xk:
            order[b + 1] = order[b]
            b -= 1
        order[b + 1] = k
    return order


@njit(cache=True)
def build_pairs(
    x: FloatArray,
    h: FloatArray,
    n_total: int,
    n_real: int,
    kernel_id: int,
    support: float,
    pair_h_id: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_w: FloatArray,
    pair_gw: FloatArray,
) -> int:
    """Fill the pair arrays for the first ``n_total`` particles; return the number of pairs.

    Particles are ordered along x on an auxiliary cell grid (:func:`sort_by_position`), then
    each particle walks its sorted neighbours up to its own support radius ``support * h_i``.
    Since every pair rule gives h_ij <= max(h_i, h_j), a pair is found by the particle with the
    larger h (the left one on ties), exactly once, and the work per particle is its own
    neighbour count however much h varies along the tube (a grid sized by the largest h would
    make every particle of a dense region test all particles of a wide cell).

    If the pair arrays are too small the search keeps counting without writing and returns
    ``-(needed)`` so the caller can grow them and call again.

    Parameters
    ----------
    x, h : float64 arrays
        Positions and smoothing lengths (real particles first, then ghosts).
    n_total, n_real : int
    kernel_id, pair_h_id : int
        Kernel and pair-smoothing-length rule ids.
    support : float
        Kernel support radius in units of h.
    pair_i, pair_j, pair_dx, pair_w, pair_gw : arrays
        Outputs (capacity = their length).
    """
    capacity = pair_i.shape[0]
    hmin = h[0]
    for k in range(1, n_total):
        hmin = min(hmin, h[k])
    order = sort_by_position(x, n_total, support * hmin)
    count = 0
    for a in range(n_total):
        i = order[a]
        xi = x[i]
        hi = h[i]
        reach = support * hi
        for direction in (1, -1):
            b = a + direction
            while 0 <= b < n_total:
                j = order[b]
                dx = xi - x[j]
                r = abs(dx)
                if r >= reach:
                    break
                b += direction
                hj = h[j]
                if hj > hi or (hj == hi and direction == -1):
                    continue  # found from j
                if i >= n_real and j >= n_real:
                    continue
                hij = pair_smoothing_length(pair_h_id, hi, hj)
                if r >= support * hij:
                    continue
                if count < capacity:
                    w, gw = pair_kernel(kernel_id, dx, hij)
                    if i < j:
                        pair_i[count] = i
                        pair_j[count] = j
                        pair_dx[count] = dx
                        pair_gw[count] = gw
                    else:
                        pair_i[count] = j
                        pair_j[count] = i
                        pair_dx[count] = -dx
                        pair_gw[count] = -gw
                    pair_w[count] = w
                count += 1
    if count > capacity:
        return -count
    return count


@njit(cache=True)
def brute_force_pair_count(
    x: FloatArray, h: FloatArray, n_total: int, n_real: int, support: float, pair_h_id: int
) -> int:
    """O(N^2) reference count of interacting pairs (tests only)."""
    count = 0
    for i in range(n_total):
        for j in range(i + 1, n_total):
            if i >= n_real and j >= n_real:
                continue
            if abs(x[i] - x[j]) < support * pair_smoothing_length(pair_h_id, h[i], h[j]):
                count += 1
    return count
