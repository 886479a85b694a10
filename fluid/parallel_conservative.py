"""The conservative energy step's passes by chunks, in parallel (numba ``parallel``;
:mod:`fluid.parallel_kernels` says how the chunks split the work, :mod:`fluid.conservative_step`
what the passes compute).

:func:`conserve_step_same_pairs` does what the serial
:func:`fluid.conservative_kernels.conserve_step` does in one call: the velocity shifts, and,
when every stage of the step has the same pairs and ghosts, one fused pass over the pairs for all
the stages (by chunks of pairs, two colours) and the check of e.  Otherwise (a pair entered or
left the support within the step: most steps at 1e4 particles and more) the solver corrects
stage by stage (:func:`conserve_stage_pairs`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .arrays import FloatArray, IntArray
from .conservative_kernels import (
    conserve_pair_range,
    conserve_stages_same_pairs,
    first_non_positive_in,
    mean_velocity_shift_in,
    same_pairs,
)
from .conservative_kernels import keep_stage as serial_keep_stage
from .parallel_kernels import first_found


@njit(cache=True, parallel=True)
def keep_stage(
    k: int,
    v: FloatArray,
    ghost_src: IntArray,
    ghost_side: IntArray,
    n_real: int,
    n_ghosts: int,
    keep_v: FloatArray,
    keep_src: IntArray,
    keep_side: IntArray,
    keep_n_ghosts: IntArray,
    copy_pairs: bool,
    n_pairs: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_ea: FloatArray,
    pair_eb: FloatArray,
    keep_i: IntArray,
    keep_j: IntArray,
    keep_ea: FloatArray,
    keep_eb: FloatArray,
    chunk_ranks: IntArray,
) -> None:
    """:func:`fluid.conservative_kernels.keep_stage`: the ghosts by the serial kernel, the
    velocities and pairs by chunks (any split of the pairs serves a copy)."""
    serial_keep_stage(
        k,
        v,
        ghost_src,
        ghost_side,
        0,
        n_ghosts,
        keep_v,
        keep_src,
        keep_side,
        keep_n_ghosts,
        False,
        0,
        pair_i,
        pair_j,
        pair_ea,
        pair_eb,
        keep_i,
        keep_j,
        keep_ea,
        keep_eb,
    )
    n_chunks = chunk_ranks.size - 1
    for c in prange(n_chunks):
        first, last = chunk_ranks[c], chunk_ranks[c + 1]
        keep_v[k, first:last] = v[first:last]
        if copy_pairs:
            low, high = n_pairs * c // n_chunks, n_pairs * (c + 1) // n_chunks
            keep_i[k, low:high] = pair_i[low:high]
            keep_j[k, low:high] = pair_j[low:high]
            keep_ea[k, low:high] = pair_ea[low:high]
            keep_eb[k, low:high] = pair_eb[low:high]


@njit(cache=True, parallel=True)
def conserve_stage_pairs(
    weight_dt: float,
    shift: FloatArray,
    n_pairs: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_ea: FloatArray,
    pair_eb: FloatArray,
    n_real: int,
    ghost_src: IntArray,
    ghost_side: IntArray,
    m: FloatArray,
    e: FloatArray,
    wall_work: FloatArray,
    chunk_pairs: IntArray,
) -> None:
    """:func:`fluid.conservative_kernels.conserve_stage_pairs` by chunks of pairs (two colours;
    the ghost pairs, which add to the wall's work, alone)."""
    n_chunks = chunk_pairs.size - 1
    for colour in range(2):
        for c in prange((n_chunks - colour + 1) // 2):
            k = 2 * c + colour
            conserve_pair_range(
                weight_dt,
                shift,
                chunk_pairs[k],
                chunk_pairs[k + 1],
                pair_i,
                pair_j,
                pair_ea,
                pair_eb,
                n_real,
                ghost_src,
                ghost_side,
                m,
                e,
                wall_work,
            )
    conserve_pair_range(
        weight_dt,
        shift,
        chunk_pairs[n_chunks],
        n_pairs,
        pair_i,
        pair_j,
        pair_ea,
        pair_eb,
        n_real,
        ghost_src,
        ghost_side,
        m,
        e,
        wall_work,
    )


@njit(cache=True, parallel=True)
def first_non_positive(e: FloatArray, n_real: int, chunk_ranks: IntArray) -> int:
    """:func:`fluid.conservative_kernels.first_non_positive` by chunks; the same particle."""
    n_chunks = chunk_ranks.size - 1
    found = np.empty(n_chunks, dtype=np.int64)
    for c in prange(n_chunks):
        found[c] = first_non_positive_in(e, chunk_ranks[c], chunk_ranks[c + 1])
    return first_found(found)


@njit(cache=True, parallel=True)
def conserve_step_same_pairs(
    w_dt: FloatArray,
    v_start: FloatArray,
    v: FloatArray,
    keep_v: FloatArray,
    shift: FloatArray,
    counts: IntArray,
    rec_i: IntArray,
    rec_j: IntArray,
    rec_ea: FloatArray,
    rec_eb: FloatArray,
    live_i: IntArray,
    live_j: IntArray,
    live_ea: FloatArray,
    live_eb: FloatArray,
    n_real: int,
    keep_src: IntArray,
    keep_side: IntArray,
    keep_n_ghosts: IntArray,
    m: FloatArray,
    e: FloatArray,
    wall_work: FloatArray,
    chunk_ranks: IntArray,
    chunk_pairs: IntArray,
) -> tuple[bool, int]:
    """:func:`fluid.conservative_kernels.conserve_step` by chunks when every stage has the
    last stage's pairs and ghosts: ``(True, first particle with e <= 0 or -1)``; else only the
    shifts are set and ``(False, -1)`` is returned (correct stage by stage).  ``chunk_pairs``:
    the last stage's chunks of pairs, which split the same pairs of every stage."""
    stages = w_dt.size
    last = stages - 1
    n_chunks = chunk_ranks.size - 1
    for c in prange(n_chunks):
        mean_velocity_shift_in(v_start, v, keep_v, stages, chunk_ranks[c], chunk_ranks[c + 1], shift)
    for k in range(last):
        if counts[k] != counts[last] or keep_n_ghosts[k] != keep_n_ghosts[last]:
            return False, -1
        for g in range(keep_n_ghosts[k]):
            if keep_src[k, g] != keep_src[last, g] or keep_side[k, g] != keep_side[last, g]:
                return False, -1
    n_pairs = counts[last]
    n_pair_chunks = chunk_pairs.size - 1
    alike = np.ones((last, n_pair_chunks), dtype=np.bool_)
    for c in prange(n_pair_chunks):
        low, high = chunk_pairs[c], chunk_pairs[c + 1]
        for k in range(last):
            alike[k, c] = same_pairs(high - low, rec_i[k, low:high], rec_j[k, low:high], live_i[low:], live_j[low:])
    tail = chunk_pairs[n_pair_chunks]
    for k in range(last):
        if not alike[k].all() or not same_pairs(
            n_pairs - tail, rec_i[k, tail:n_pairs], rec_j[k, tail:n_pairs], live_i[tail:], live_j[tail:]
        ):
            return False, -1
    for colour in range(2):
        for cc in prange((n_pair_chunks - colour + 1) // 2):
            c = 2 * cc + colour
            low, high = chunk_pairs[c], chunk_pairs[c + 1]
            fused_range(
                w_dt,
                shift,
                low,
                high,
                live_i,
                live_j,
                rec_ea,
                rec_eb,
                live_ea,
                live_eb,
                n_real,
                keep_src[last],
                keep_side[last],
                m,
                e,
                wall_work,
            )
    fused_range(
        w_dt,
        shift,
        tail,
        n_pairs,
        live_i,
        live_j,
        rec_ea,
        rec_eb,
        live_ea,
        live_eb,
        n_real,
        keep_src[last],
        keep_side[last],
        m,
        e,
        wall_work,
    )
    found = np.empty(n_chunks, dtype=np.int64)
    for c in prange(n_chunks):
        found[c] = first_non_positive_in(e, chunk_ranks[c], chunk_ranks[c + 1])
    return True, first_found(found)


@njit(cache=True)
def fused_range(
    w_dt: FloatArray,
    shift: FloatArray,
    low: int,
    high: int,
    pair_i: IntArray,
    pair_j: IntArray,
    rec_ea: FloatArray,
    rec_eb: FloatArray,
    live_ea: FloatArray,
    live_eb: FloatArray,
    n_real: int,
    ghost_src: IntArray,
    ghost_side: IntArray,
    m: FloatArray,
    e: FloatArray,
    wall_work: FloatArray,
) -> None:
    """:func:`fluid.conservative_kernels.conserve_stages_same_pairs` over the pairs ``low ..
    high-1`` (on views from 0)."""
    conserve_stages_same_pairs(
        w_dt,
        shift,
        high - low,
        pair_i[low:high],
        pair_j[low:high],
        rec_ea[:, low:high],
        rec_eb[:, low:high],
        live_ea[low:high],
        live_eb[low:high],
        n_real,
        ghost_src,
        ghost_side,
        m,
        e,
        wall_work,
    )
