"""Cell-list neighbour search in the plane: the candidate pairs of the real particles.

The real particles are sorted into square cells by a counting sort (O(N)) and their x, y, h
copied in that order, so that the cells of one row of the grid are one contiguous run of the
copies.  The cells are ``cell_factor`` times the smallest search radius, so a particle with a
larger h scans more rings of cells: each pair is recorded once, by its *owner*, the particle with
the larger h (ties: the earlier in cell order), if it lies within ``radius_factor`` times the
owner's h.  Every pair rule gives h_ij <= max(h_i, h_j), so with ``radius_factor`` >= the
kernel's support every interacting pair is a candidate (:mod:`fluid.planar.pair_list` keeps
them, with a skin, and filters them exactly at every stage).  The cost is O(N) per search
whatever the spread of h (no cell is sized by the largest h).

Periodic directions use the minimum image: the cells tile the period exactly, a particle's
cell index is taken modulo the period, and a run of cells across the period's end is read with
its coordinates shifted by the period (where the scan covers the whole period, each separation
is wrapped into (-L/2, L/2] instead).  Positions need not be wrapped.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..arrays import BoolArray, FloatArray, Int32Array, IntArray
from ..neighbours import pair_smoothing_length

#: returned by :func:`candidate_pairs` when a particle's support reaches half a period or more
PERIOD_TOO_SHORT = -1
#: cell size over the smallest support radius: cells of half the radius make a particle scan
#: 6.25 r^2 of area for the pi r^2 of its support (9 r^2 with cells of one radius)
CELL_FACTOR = 0.5


@njit(cache=True)
def _wrap(d: float, period: float) -> float:
    if period > 0.0:
        return d - period * math.floor(d / period + 0.5)
    return d


@njit(cache=True)
def _into_period(c: float, low: float, period: float) -> float:
    if period > 0.0:
        return low + (c - low) % period
    return c


@njit(cache=True)
def _axis_cells(coord: FloatArray, n_total: int, low: float, period: float, cell: float) -> tuple[float, int, float]:
    """``(origin, n_cells, size)`` of the cells along one axis."""
    if period > 0.0:
        n = max(int(period / cell), 1)
        return low, n, period / n
    lo = coord[0]
    hi = coord[0]
    for k in range(1, n_total):
        lo = min(lo, coord[k])
        hi = max(hi, coord[k])
    n = max(int((hi - lo) / cell) + 1, 1)
    return lo, n, cell


@njit(cache=True)
def _cell_index(c: float, origin: float, n: int, size: float, period: float) -> int:
    if period > 0.0:
        return min(int((_into_period(c, origin, period) - origin) / size), n - 1)
    k = int((c - origin) / size)
    return min(max(k, 0), n - 1)


@njit(cache=True)
def candidate_pairs(
    x: FloatArray,
    y: FloatArray,
    h: FloatArray,
    n: int,
    radius_factor: float,
    low: FloatArray,
    period: FloatArray,
    cell_factor: float,
    max_cells: int,
    cand_i: Int32Array,
    cand_j: Int32Array,
    chunks: IntArray,
) -> tuple[int, int]:
    """Fill ``cand_i``/``cand_j`` with the pairs of the first ``n`` particles within
    ``radius_factor`` times the larger h; return ``(their number, chunks)``, the number being
    ``-(needed)`` when the arrays are too short, or :data:`PERIOD_TOO_SHORT` when a search
    radius reaches half a period.

    ``low``/``period`` (2 each): the periodic directions' lower bound and period (period 0:
    not periodic).  At most ``max_cells`` cells are used (the cell size grows instead).

    Chunks (for threads): bands of whole rows of cells, each at least twice as high as the
    farthest any owner scans (``2 k_y`` rows), at most ``chunks.size - 1`` of them (an even
    number when y is periodic); ``chunks[c]`` is the first candidate of band c (``chunks[0]`` =
    0, ``chunks[bands]`` = the number).  So a pair's particles lie in its owner's band or a
    neighbouring one, and the bands of one parity, with a band between any two, write into
    disjoint sets of particles.  One chunk where the bands would not fit.
    """
    n_total = n
    h_min = h[0]
    h_max = h[0]
    for k in range(1, n_total):
        h_min = min(h_min, h[k])
        h_max = max(h_max, h[k])
    for axis in range(2):
        if period[axis] > 0.0 and 2.0 * radius_factor * h_max >= period[axis]:
            return PERIOD_TOO_SHORT, 1
    cell = cell_factor * radius_factor * h_min
    ox, nx, sx = _axis_cells(x, n_total, low[0], period[0], cell)
    oy, ny, sy = _axis_cells(y, n_total, low[1], period[1], cell)
    while nx * ny > max_cells:  # a few tiny h: coarser cells, more rings to scan
        cell *= 1.5
        ox, nx, sx = _axis_cells(x, n_total, low[0], period[0], cell)
        oy, ny, sy = _axis_cells(y, n_total, low[1], period[1], cell)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    cell_of = np.empty(n_total, dtype=np.int64)
    for k in range(n_total):
        c = _cell_index(y[k], oy, ny, sy, period[1]) * nx + _cell_index(x[k], ox, nx, sx, period[0])
        cell_of[k] = c
        start[c + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    members = np.empty(n_total, dtype=np.int64)
    fill = start[: nx * ny].copy()
    for k in range(n_total):
        members[fill[cell_of[k]]] = k
        fill[cell_of[k]] += 1
    xs = np.empty(n_total)
    ys = np.empty(n_total)
    hs = np.empty(n_total)
    for s in range(n_total):  # wrapped into the period: a run's shift is then exact
        xs[s] = _into_period(x[members[s]], low[0], period[0])
        ys[s] = _into_period(y[members[s]], low[1], period[1])
        hs[s] = h[members[s]]
    band = 2 * int(math.ceil(radius_factor * h_max / sy))  # rows of cells per chunk, at least
    n_bands = max(1, min(ny // max(band, 1), chunks.size - 1))
    if period[1] > 0.0 and (n_bands % 2 == 1 or 2 * (band // 2) + 1 >= ny):
        n_bands = n_bands - 1 if n_bands > 2 and 2 * (band // 2) + 1 < ny else 1
    chunks[0] = 0
    next_band = 1
    count = 0
    capacity = cand_i.shape[0]
    for a in range(n_total):  # owners in cell order: memory locality of the neighbours
        while next_band < n_bands and cell_of[members[a]] >= (next_band * ny // n_bands) * nx:
            chunks[next_band] = count
            next_band += 1
        ia = members[a]
        ha = hs[a]
        reach = radius_factor * ha
        reach2 = reach * reach
        c = cell_of[members[a]]
        cx = c % nx
        cy = c // nx
        kx = int(math.ceil(reach / sx))
        ky = int(math.ceil(reach / sy))
        wrap_x = period[0] > 0.0 and 2 * kx + 1 >= nx
        wrap_y = period[1] > 0.0 and 2 * ky + 1 >= ny
        rows = (0, ny) if wrap_y else (cy - ky, cy + ky + 1)
        cols = (0, nx) if wrap_x else (cx - kx, cx + kx + 1)
        for row_raw in range(rows[0], rows[1]):
            row = row_raw
            shift_y = 0.0
            if period[1] > 0.0 and not wrap_y:
                row = row_raw % ny
                shift_y = (row_raw - row) / ny * period[1]
            elif row < 0 or row >= ny:
                continue
            # the columns as at most two runs of contiguous cells (split at a period's end)
            lo = cols[0]
            hi = cols[1]
            if period[0] <= 0.0:
                lo = max(lo, 0)
                hi = min(hi, nx)
            for part in range(2):
                if period[0] > 0.0 and not wrap_x:
                    if part == 0:
                        seg_lo, seg_hi = max(lo, 0), min(hi, nx)
                        shift_x = 0.0
                    elif lo < 0:
                        seg_lo, seg_hi = lo + nx, nx
                        shift_x = -period[0]
                    else:
                        seg_lo, seg_hi = 0, hi - nx
                        shift_x = period[0]
                elif part == 0:
                    seg_lo, seg_hi, shift_x = lo, hi, 0.0
                else:
                    break
                if seg_hi <= seg_lo:
                    continue
                xa = xs[a] - shift_x
                ya = ys[a] - shift_y
                for b in range(start[row * nx + seg_lo], start[row * nx + seg_hi]):
                    dx = xa - xs[b]
                    dy = ya - ys[b]
                    if wrap_x:
                        dx = _wrap(dx, period[0])
                    if wrap_y:
                        dy = _wrap(dy, period[1])
                    r2 = dx * dx + dy * dy
                    if r2 >= reach2:
                        continue  # beyond a's radius, the larger one if a owns the pair
                    hb = hs[b]
                    if hb > ha or (hb == ha and b <= a):
                        continue  # b owns the pair (or b is a)
                    if count < capacity:
                        cand_i[count] = ia
                        cand_j[count] = members[b]
                    count += 1
    while next_band <= n_bands:
        chunks[next_band] = count
        next_band += 1
    if count > capacity:
        return -count, n_bands
    return count, n_bands


@njit(cache=True)
def brute_force_pairs(
    x: FloatArray,
    y: FloatArray,
    h: FloatArray,
    n_total: int,
    n_real: int,
    support: float,
    pair_h_id: int,
    period: FloatArray,
) -> BoolArray:
    """O(N^2) reference: the interacting pairs as a boolean matrix (tests only)."""
    out = np.zeros((n_total, n_total), dtype=np.bool_)
    for i in range(n_total):
        for j in range(i + 1, n_total):
            if i >= n_real and j >= n_real:
                continue
            dx = _wrap(x[i] - x[j], period[0])
            dy = _wrap(y[i] - y[j], period[1])
            hij = pair_smoothing_length(pair_h_id, h[i], h[j])
            if dx * dx + dy * dy < (support * hij) ** 2:
                out[i, j] = True
                out[j, i] = True
    return out
