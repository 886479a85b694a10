"""Compiled passes of the conservative energy step (:mod:`fluid.conservative_step` says why and
what they compute)."""

from __future__ import annotations

import math

from numba import njit

from .arrays import FloatArray, IntArray


@njit(cache=True)
def mean_velocity_shift(
    v_start: FloatArray, v: FloatArray, keep_v: FloatArray, n_stages: int, n_real: int, shift: FloatArray
) -> None:
    """shift[k, i] = vbar_i - v_i^(k), vbar = (v^n + v^(n+1))/2: how far each stage's velocity
    is from the step's mean one."""
    mean_velocity_shift_in(v_start, v, keep_v, n_stages, 0, n_real, shift)


@njit(cache=True)
def mean_velocity_shift_in(
    v_start: FloatArray, v: FloatArray, keep_v: FloatArray, n_stages: int, first: int, last: int, shift: FloatArray
) -> None:
    """:func:`mean_velocity_shift` for the particles ``first .. last-1`` (on views from 0)."""
    v_start, v = v_start[first:last], v[first:last]
    for k in range(n_stages):
        row, kept = shift[k, first:last], keep_v[k, first:last]
        for i in range(last - first):
            row[i] = 0.5 * (v_start[i] + v[i]) - kept[i]


@njit(cache=True)
def same_pairs(n_pairs: int, i0: IntArray, j0: IntArray, i1: IntArray, j1: IntArray) -> bool:
    """Whether two stages' pair lists hold the same pairs in the same order (the usual case:
    the canonical order is a function of x and h, which change little within a step)."""
    for p in range(n_pairs):
        if i0[p] != i1[p] or j0[p] != j1[p]:
            return False
    return True


@njit(cache=True)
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
) -> None:
    """Move one stage's pair work from its velocities to the step's mean ones
    (:mod:`fluid.conservative_step`): e_i += b_k dt A_p (shift_i - shift_j), e_j += b_k dt B_p
    (shift_i - shift_j); a mirror ghost (velocity 2 v_wall - v_source, the wall's prescribed)
    shifts by minus its source's shift, and the real particle's side of the exchange goes to the
    wall's work."""
    conserve_pair_range(
        weight_dt, shift, 0, n_pairs, pair_i, pair_j, pair_ea, pair_eb, n_real, ghost_src, ghost_side, m, e, wall_work
    )


@njit(cache=True)
def conserve_pair_range(
    weight_dt: float,
    shift: FloatArray,
    first: int,
    last: int,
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
) -> None:
    """:func:`conserve_stage_pairs` over pairs ``first .. last-1``."""
    pair_i, pair_j = pair_i[first:last], pair_j[first:last]
    pair_ea, pair_eb = pair_ea[first:last], pair_eb[first:last]
    for p in range(last - first):
        i = pair_i[p]
        j = pair_j[p]
        di = shift[i]
        if j < n_real:
            dij = di - shift[j]
            e[i] += weight_dt * pair_ea[p] * dij
            e[j] += weight_dt * pair_eb[p] * dij
        else:
            g = j - n_real
            dg = -shift[ghost_src[g]]
            e[i] += weight_dt * pair_ea[p] * (di - dg)
            wall_work[ghost_side[g]] += weight_dt * m[i] * (pair_eb[p] * di - pair_ea[p] * dg)


@njit(cache=True)
def first_non_positive(e: FloatArray, n_real: int) -> int:
    """The first particle whose e is not > 0 (or not finite), else -1."""
    return first_non_positive_in(e, 0, n_real)


@njit(cache=True)
def first_non_positive_in(e: FloatArray, first: int, last: int) -> int:
    """:func:`first_non_positive` among the particles ``first .. last-1``."""
    values = e[first:last]
    for i in range(last - first):
        if not (values[i] > 0.0 and values[i] < math.inf):
            return first + i
    return -1


@njit(cache=True)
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
) -> None:
    """Stage ``k``'s velocities, ghosts and (with ``copy_pairs``) pair list and coefficients, in
    one compiled call; the rows must be long enough."""
    for i in range(n_real):
        keep_v[k, i] = v[i]
    for g in range(n_ghosts):
        keep_src[k, g] = ghost_src[g]
        keep_side[k, g] = ghost_side[g]
    keep_n_ghosts[k] = n_ghosts
    if copy_pairs:
        for p in range(n_pairs):
            keep_i[k, p] = pair_i[p]
            keep_j[k, p] = pair_j[p]
            keep_ea[k, p] = pair_ea[p]
            keep_eb[k, p] = pair_eb[p]


@njit(cache=True)
def conserve_step(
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
) -> int:
    """The whole correction of a step in one compiled call: the velocity shifts, one fused pass
    over the pairs when every stage has the same pairs and ghosts (the usual case), else one pass
    per stage; returns :func:`first_non_positive` of the result.

    Stage k < K-1 (K = ``w_dt.size``) has its pairs in row k of ``rec_*``, the last stage in
    ``live_*`` (the pair list itself).  Measured at 3204 particles with SSP-RK3: 2.4 ns per pair
    and stage apart, 1.2 fused.
    """
    stages = w_dt.size
    mean_velocity_shift(v_start, v, keep_v, stages, n_real, shift)
    last = stages - 1
    alike = True
    for k in range(last):
        if counts[k] != counts[last] or keep_n_ghosts[k] != keep_n_ghosts[last]:
            alike = False
            break
        for g in range(keep_n_ghosts[k]):
            if keep_src[k, g] != keep_src[last, g] or keep_side[k, g] != keep_side[last, g]:
                alike = False
                break
        if not alike or not same_pairs(counts[k], rec_i[k], rec_j[k], live_i, live_j):
            alike = False
            break
    if alike:
        conserve_stages_same_pairs(
            w_dt,
            shift,
            counts[last],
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
    else:
        for k in range(last):
            conserve_stage_pairs(
                w_dt[k],
                shift[k],
                counts[k],
                rec_i[k],
                rec_j[k],
                rec_ea[k],
                rec_eb[k],
                n_real,
                keep_src[k],
                keep_side[k],
                m,
                e,
                wall_work,
            )
        conserve_stage_pairs(
            w_dt[last],
            shift[last],
            counts[last],
            live_i,
            live_j,
            live_ea,
            live_eb,
            n_real,
            keep_src[last],
            keep_side[last],
            m,
            e,
            wall_work,
        )
    return first_non_positive(e, n_real)


@njit(cache=True)
def conserve_stages_same_pairs(
    w_dt: FloatArray,
    shift: FloatArray,
    n_pairs: int,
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
    """:func:`conserve_stage_pairs` of every stage in one pass, when they all have the same pairs
    and ghosts (the stages before the last in the rows of ``rec_ea`` / ``rec_eb``): written out
    for two and three stages (a loop over the stages inside the pair loop measured slower than
    separate passes), one pass per stage for more."""
    stages = w_dt.size
    if stages == 2:
        fused_two_stages(
            w_dt[0],
            w_dt[1],
            shift[0],
            shift[1],
            n_pairs,
            pair_i,
            pair_j,
            rec_ea[0],
            rec_eb[0],
            live_ea,
            live_eb,
            n_real,
            ghost_src,
            ghost_side,
            m,
            e,
            wall_work,
        )
    elif stages == 3:
        fused_three_stages(
            w_dt[0],
            w_dt[1],
            w_dt[2],
            shift[0],
            shift[1],
            shift[2],
            n_pairs,
            pair_i,
            pair_j,
            rec_ea[0],
            rec_eb[0],
            rec_ea[1],
            rec_eb[1],
            live_ea,
            live_eb,
            n_real,
            ghost_src,
            ghost_side,
            m,
            e,
            wall_work,
        )
    else:
        for k in range(stages - 1):
            conserve_stage_pairs(
                w_dt[k],
                shift[k],
                n_pairs,
                pair_i,
                pair_j,
                rec_ea[k],
                rec_eb[k],
                n_real,
                ghost_src,
                ghost_side,
                m,
                e,
                wall_work,
            )
        conserve_stage_pairs(
            w_dt[stages - 1],
            shift[stages - 1],
            n_pairs,
            pair_i,
            pair_j,
            live_ea,
            live_eb,
            n_real,
            ghost_src,
            ghost_side,
            m,
            e,
            wall_work,
        )


@njit(cache=True)
def fused_two_stages(
    w0: float,
    w1: float,
    s0: FloatArray,
    s1: FloatArray,
    n_pairs: int,
    pair_i: IntArray,
    pair_j: IntArray,
    ea0: FloatArray,
    eb0: FloatArray,
    ea1: FloatArray,
    eb1: FloatArray,
    n_real: int,
    ghost_src: IntArray,
    ghost_side: IntArray,
    m: FloatArray,
    e: FloatArray,
    wall_work: FloatArray,
) -> None:
    """Two stages' :func:`conserve_pair_range` in one pass (stage weights w_k = b_k dt, velocity
    shifts s_k)."""
    for p in range(n_pairs):
        i = pair_i[p]
        j = pair_j[p]
        a0 = w0 * ea0[p]
        a1 = w1 * ea1[p]
        if j < n_real:
            d0 = s0[i] - s0[j]
            d1 = s1[i] - s1[j]
            e[i] += a0 * d0 + a1 * d1
            e[j] += w0 * eb0[p] * d0 + w1 * eb1[p] * d1
        else:
            g = j - n_real
            source = ghost_src[g]
            di0, di1 = s0[i], s1[i]
            dg0, dg1 = -s0[source], -s1[source]
            e[i] += a0 * (di0 - dg0) + a1 * (di1 - dg1)
            wall_work[ghost_side[g]] += m[i] * (w0 * eb0[p] * di0 - a0 * dg0 + w1 * eb1[p] * di1 - a1 * dg1)


@njit(cache=True)
def fused_three_stages(
    w0: float,
    w1: float,
    w2: float,
    s0: FloatArray,
    s1: FloatArray,
    s2: FloatArray,
    n_pairs: int,
    pair_i: IntArray,
    pair_j: IntArray,
    ea0: FloatArray,
    eb0: FloatArray,
    ea1: FloatArray,
    eb1: FloatArray,
    ea2: FloatArray,
    eb2: FloatArray,
    n_real: int,
    ghost_src: IntArray,
    ghost_side: IntArray,
    m: FloatArray,
    e: FloatArray,
    wall_work: FloatArray,
) -> None:
    """Three stages' :func:`conserve_pair_range` in one pass (SSP-RK3)."""
    for p in range(n_pairs):
        i = pair_i[p]
        j = pair_j[p]
        a0 = w0 * ea0[p]
        a1 = w1 * ea1[p]
        a2 = w2 * ea2[p]
        if j < n_real:
            d0 = s0[i] - s0[j]
            d1 = s1[i] - s1[j]
            d2 = s2[i] - s2[j]
            e[i] += a0 * d0 + a1 * d1 + a2 * d2
            e[j] += w0 * eb0[p] * d0 + w1 * eb1[p] * d1 + w2 * eb2[p] * d2
        else:
            g = j - n_real
            source = ghost_src[g]
            di0, di1, di2 = s0[i], s1[i], s2[i]
            dg0, dg1, dg2 = -s0[source], -s1[source], -s2[source]
            e[i] += a0 * (di0 - dg0) + a1 * (di1 - dg1) + a2 * (di2 - dg2)
            wall_work[ghost_side[g]] += m[i] * (
                w0 * eb0[p] * di0 - a0 * dg0 + w1 * eb1[p] * di1 - a1 * dg1 + w2 * eb2[p] * di2 - a2 * dg2
            )
