"""Compiled kernels of the planar pair list (:mod:`fluid.planar.pair_list`): whether the
candidates still hold, the candidates with ghosts, and their filter to the interacting pairs
with their kernel values."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..arrays import FloatArray, Int32Array, IntArray
from ..kernel_functions import exp_negative
from ..kernels import GAUSSIAN_ID, WIDE_GAUSSIAN_ID, kernel_w_dw
from ..neighbours import pair_smoothing_length
from .search import _wrap

#: dtype of the pair and candidate indices (half the memory of int64; ample for 2^31 particles)
INDEX = np.int32
#: the 2D Gaussian's normalisation for h = 1, 1 / pi
GAUSSIAN_NORM_2D = 1.0 / math.pi


@njit(cache=True)
def candidates_hold(
    x: FloatArray,
    y: FloatArray,
    h: FloatArray,
    n: int,
    x0: FloatArray,
    y0: FloatArray,
    h0: FloatArray,
    skin: float,
    support: float,
    period: FloatArray,
) -> bool:
    """Whether no pair outside the candidates can be within support: the bound with the
    largest growth of h, or the one with each particle's own (:mod:`fluid.planar.pair_list`)."""
    growth = 0.0
    for k in range(n):
        growth = max(growth, h[k] / h0[k])
    margin = 0.5 * (skin - growth) * support
    global_holds = growth < skin
    own_holds = True
    for k in range(n):
        dx = _wrap(x[k] - x0[k], period[0])
        dy = _wrap(y[k] - y0[k], period[1])
        d = math.sqrt(dx * dx + dy * dy)
        global_holds = global_holds and d <= margin * h0[k]
        own_holds = own_holds and 2.0 * (d + support * max(h[k] - h0[k], 0.0)) <= (skin - 1.0) * support * h0[k]
        if not (global_holds or own_holds):
            return False
    return True


@njit(cache=True)
def candidates_by_particle(
    n_real: int, n_cand: int, cand_i: Int32Array, cand_j: Int32Array
) -> tuple[IntArray, Int32Array]:
    """``(start, index)``: the candidates of particle k (as i or j) are ``index[start[k] :
    start[k + 1]]``, in increasing order."""
    start = np.zeros(n_real + 1, dtype=np.int64)
    for c in range(n_cand):
        start[cand_i[c] + 1] += 1
        start[cand_j[c] + 1] += 1
    for k in range(n_real):
        start[k + 1] += start[k]
    index = np.empty(2 * n_cand, dtype=INDEX)
    fill = start[:n_real].copy()
    for c in range(n_cand):
        index[fill[cand_i[c]]] = c
        fill[cand_i[c]] += 1
        index[fill[cand_j[c]]] = c
        fill[cand_j[c]] += 1
    return start, index


@njit(cache=True)
def ghost_candidates(
    n_real: int,
    n_ghosts: int,
    ghost_src: IntArray,
    cand_i: Int32Array,
    cand_j: Int32Array,
    by_particle_start: IntArray,
    by_particle: Int32Array,
) -> tuple[Int32Array, Int32Array]:
    """``(i, j)`` arrays of the pairs of real particles with ghosts that may interact: each
    ghost with its source, then, source by source, each particle of a candidate with the source
    and the source's ghosts.  Only the candidates of the ghosts' sources are read
    (:func:`candidates_by_particle`): a wall's ghosts come from a thin layer of the gas."""
    if n_ghosts == 0:
        return np.empty(0, dtype=INDEX), np.empty(0, dtype=INDEX)
    first = np.zeros(n_real + 1, dtype=np.int64)  # the ghosts of source s: by_source[first[s]:]
    for g in range(n_ghosts):
        first[ghost_src[g] + 1] += 1
    for s in range(n_real):
        first[s + 1] += first[s]
    by_source = np.empty(n_ghosts, dtype=np.int64)
    fill = first[:n_real].copy()
    for g in range(n_ghosts):
        by_source[fill[ghost_src[g]]] = n_real + g
        fill[ghost_src[g]] += 1
    count = n_ghosts
    for s in range(n_real):
        count += (first[s + 1] - first[s]) * (by_particle_start[s + 1] - by_particle_start[s])
    out_i = np.empty(count, dtype=INDEX)
    out_j = np.empty(count, dtype=INDEX)
    for g in range(n_ghosts):
        out_i[g] = ghost_src[g]
        out_j[g] = n_real + g
    k = n_ghosts
    for s in range(n_real):
        if first[s + 1] == first[s]:
            continue
        for q in range(by_particle_start[s], by_particle_start[s + 1]):
            c = by_particle[q]
            other = cand_j[c] if cand_i[c] == s else cand_i[c]
            for g in range(first[s], first[s + 1]):
                out_i[k] = other
                out_j[k] = by_source[g]
                k += 1
    return out_i, out_j


@njit(cache=True)
def filter_pairs(
    x: FloatArray,
    y: FloatArray,
    h: FloatArray,
    kernel_id: int,
    support: float,
    pair_h_id: int,
    period: FloatArray,
    n_cand: int,
    cand_i: Int32Array,
    cand_j: Int32Array,
    n_more: int,
    more_i: Int32Array,
    more_j: Int32Array,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_w: FloatArray,
    pair_f: FloatArray,
) -> int:
    """The interacting pairs among the candidates (``cand_i/j``, then ``more_i/j``): those
    within support, with their kernel values.  Returns their number, or ``-(needed)`` when the
    pair arrays are too short.

    Two loops: the selection (branches) keeps h_ij and r^2 of each pair in its ``w`` and ``f``
    slots, then :func:`pair_kernel_values` turns them into W and (dW/dr)/r without a branch
    (a loop the compiler vectorises)."""
    count = select_pairs(x, y, h, support, pair_h_id, period, cand_i, cand_j, 0, n_cand, 0, True, pair_i, pair_j,
                         pair_dx, pair_dy, pair_w, pair_f)  # fmt: skip
    count += select_pairs(x, y, h, support, pair_h_id, period, more_i, more_j, 0, n_more, count, True, pair_i,
                          pair_j, pair_dx, pair_dy, pair_w, pair_f)  # fmt: skip
    if count > pair_i.shape[0]:
        return -count
    pair_kernel_values(kernel_id, pair_w[:count], pair_f[:count])
    return count


@njit(cache=True)
def select_pairs(
    x: FloatArray,
    y: FloatArray,
    h: FloatArray,
    support: float,
    pair_h_id: int,
    period: FloatArray,
    cand_i: Int32Array,
    cand_j: Int32Array,
    first: int,
    last: int,
    offset: int,
    write: bool,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_w: FloatArray,
    pair_f: FloatArray,
) -> int:
    """How many of the candidates ``first .. last-1`` are within support; with ``write``, they
    go from place ``offset`` on (as far as the arrays hold) with h_ij and r^2 in their ``w``
    and ``f`` slots (for :func:`pair_kernel_values`).

    Without a branch on the distance (one in three candidates is out: a branch the processor
    mispredicts): every candidate is written at the next place, which only a pair within
    support takes; so the place after the last pair may be written too (never beyond
    ``offset + last - first`` nor the arrays' end)."""
    count = offset
    capacity = pair_i.shape[0]
    for c in range(first, last):
        i = cand_i[c]
        j = cand_j[c]
        dx = _wrap(x[i] - x[j], period[0])
        dy = _wrap(y[i] - y[j], period[1])
        r2 = dx * dx + dy * dy
        hij = pair_smoothing_length(pair_h_id, h[i], h[j])
        radius = support * hij
        if write and count < capacity:
            pair_i[count] = i
            pair_j[count] = j
            pair_dx[count] = dx
            pair_dy[count] = dy
            pair_w[count] = hij
            pair_f[count] = r2
        count += 1 if r2 < radius * radius else 0
    return count - offset


@njit(cache=True, error_model="numpy")
def pair_kernel_values(kernel_id: int, w: FloatArray, f: FloatArray) -> None:
    """In place, from h_ij in ``w`` and r^2 in ``f``: W_ij into ``w`` and (dW/dr)/r into ``f``
    (2D).  The Gaussian's (dW/dr)/r is -2 W / h^2 (no square root) and its exponential is
    :func:`fluid.kernel_functions.exp_negative` (within 5e-16 of libm's; a loop of it
    vectorises); the other kernels by :func:`fluid.kernels.kernel_w_dw`, zero gradient for
    coincident particles."""
    if kernel_id == GAUSSIAN_ID or kernel_id == WIDE_GAUSSIAN_ID:
        for k in range(w.size):
            inv_h2 = 1.0 / (w[k] * w[k])
            value = GAUSSIAN_NORM_2D * inv_h2 * exp_negative(f[k] * inv_h2)
            w[k] = value
            f[k] = -2.0 * value * inv_h2
        return
    for k in range(w.size):
        inv_h = 1.0 / w[k]
        r = math.sqrt(f[k])
        value, slope = kernel_w_dw(kernel_id, r * inv_h, 1.0, 2)
        w[k] = value * inv_h * inv_h
        f[k] = slope * inv_h * inv_h * inv_h / r if r > 0.0 else 0.0
