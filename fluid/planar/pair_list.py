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

and the search is redone when they do not.  ``skin`` only sets how often that happens, never
which pairs are found: the candidates are filtered exactly (r < support * h_ij) at every stage.
(In a periodic direction the skin shrinks, not below 1, where the search radius would reach
half the period.)

Ghost pairs (real particle i, mirror ghost g of source s) need no search: reflection across a
wall moves a point of the gas side away from every other point of it, |x_i - M x_s| >= |x_i -
x_s| (and so does the point reflection of a corner ghost), so every interacting ghost pair comes
from a real pair within support, a candidate, or from i's own mirror.  Ghosts are made anew
every stage; their pairs are found from the candidates and the ghosts' sources.

Pair arrays: ``i``, ``j`` (a ghost, index >= ``n_real``, is always ``j``), ``dx``, ``dy`` =
x_i - x_j (minimum image), ``w`` = W_ij and ``f`` = (dW/dr)/r, so that grad_i W_ij = f x_ij; all
with the pair smoothing length h_ij.  The order follows the candidates, so the saved state
holds them (:meth:`PlanarPairList.state`): a restored run repeats bit for bit.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from numba import njit

from ..arrays import FloatArray, Int32Array, IntArray
from ..kernel_functions import exp_negative
from ..kernels import GAUSSIAN_ID, WIDE_GAUSSIAN_ID, kernel_w_dw
from ..neighbours import pair_smoothing_length
from .search import CELL_FACTOR, PERIOD_TOO_SHORT, _wrap, candidate_pairs

#: dtype of the pair and candidate indices (half the memory of int64; ample for 2^31 particles)
INDEX = np.int32
#: candidates within this many support radii.  Measured on Noh's implosion at 100 x 100
#: (docs/measurements/planar.md, "Performance"): the search then runs every few steps.
DEFAULT_SKIN = 1.2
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
    largest growth of h, or the one with each particle's own (module docstring)."""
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
def ghost_candidates(
    n_real: int, n_ghosts: int, ghost_src: IntArray, n_cand: int, cand_i: Int32Array, cand_j: Int32Array
) -> tuple[Int32Array, Int32Array]:
    """``(i, j)`` arrays of the pairs of real particles with ghosts that may interact: each
    ghost with its source, and each candidate's particles with the other one's ghosts."""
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
    for c in range(n_cand):
        count += first[cand_j[c] + 1] - first[cand_j[c]] + first[cand_i[c] + 1] - first[cand_i[c]]
    out_i = np.empty(count, dtype=INDEX)
    out_j = np.empty(count, dtype=INDEX)
    for g in range(n_ghosts):
        out_i[g] = ghost_src[g]
        out_j[g] = n_real + g
    k = n_ghosts
    for c in range(n_cand):
        i = cand_i[c]
        j = cand_j[c]
        for q in range(first[j], first[j + 1]):
            out_i[k] = i
            out_j[k] = by_source[q]
            k += 1
        for q in range(first[i], first[i + 1]):
            out_i[k] = j
            out_j[k] = by_source[q]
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
    count = 0
    capacity = pair_i.shape[0]
    for part in range(2):
        first, second, n = (cand_i, cand_j, n_cand) if part == 0 else (more_i, more_j, n_more)
        for c in range(n):
            i = first[c]
            j = second[c]
            dx = _wrap(x[i] - x[j], period[0])
            dy = _wrap(y[i] - y[j], period[1])
            r2 = dx * dx + dy * dy
            hij = pair_smoothing_length(pair_h_id, h[i], h[j])
            radius = support * hij
            if r2 >= radius * radius:
                continue
            if count < capacity:
                pair_i[count] = i
                pair_j[count] = j
                pair_dx[count] = dx
                pair_dy[count] = dy
                pair_w[count] = hij
                pair_f[count] = r2
            count += 1
    if count > capacity:
        return -count
    pair_kernel_values(kernel_id, pair_w[:count], pair_f[:count])
    return count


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
        self, n_real: int, capacity: int, skin: float = DEFAULT_SKIN, cell_factor: float = CELL_FACTOR
    ) -> None:
        self.skin, self.cell_factor = skin, cell_factor
        self._allocate(max(int(capacity), 16))
        self.cand_i = np.empty(max(int(skin * skin * capacity), 16), dtype=INDEX)
        self.cand_j = np.empty_like(self.cand_i)
        self.n_cand = 0
        self.x0, self.y0, self.h0 = np.empty(n_real), np.empty(n_real), np.empty(n_real)
        self.valid = False
        self.search_skin = skin
        self.count = 0
        self.searches = 0

    def _allocate(self, capacity: int) -> None:
        for name in self.ARRAYS:
            setattr(self, name, np.empty(capacity, dtype=INDEX if name in "ij" else float))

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
        n = candidate_pairs(
            x, y, h, n_real, skin * support, low, period, self.cell_factor, 4 * n_real + 16, self.cand_i, self.cand_j
        )
        if n < PERIOD_TOO_SHORT:
            self.cand_i = np.empty(int(math.ceil(1.25 * -n)), dtype=INDEX)
            self.cand_j = np.empty_like(self.cand_i)
            n = candidate_pairs(
                x,
                y,
                h,
                n_real,
                skin * support,
                low,
                period,
                self.cell_factor,
                4 * n_real + 16,
                self.cand_i,
                self.cand_j,
            )
        if n == PERIOD_TOO_SHORT:
            return n
        self.search_skin = skin
        self.n_cand = n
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
        more_i, more_j = ghost_candidates(n_real, n_total - n_real, ghost_src, self.n_cand, self.cand_i, self.cand_j)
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
        n = filter_pairs(*args, self.i, self.j, self.dx, self.dy, self.w, self.f)
        if n < 0:
            self._allocate(int(math.ceil(1.25 * -n)))
            n = filter_pairs(*args, self.i, self.j, self.dx, self.dy, self.w, self.f)
        self.count = n
        return n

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
        }

    def set_state(self, state: Mapping[str, Any]) -> None:
        n = state["n_cand"]
        if n > self.cand_i.size:
            self.cand_i = np.empty(n, dtype=INDEX)
            self.cand_j = np.empty_like(self.cand_i)
        self.cand_i[:n], self.cand_j[:n] = state["cand_i"], state["cand_j"]
        self.n_cand, self.valid, self.search_skin = n, state["valid"], state["search_skin"]
        self.x0[:], self.y0[:], self.h0[:] = state["x0"], state["y0"], state["h0"]
