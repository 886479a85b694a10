"""Multi-threaded forms of the kernels of the default configuration (numba ``parallel``).

Used when ``FluidConfig.threads > 1`` (:mod:`fluid.parallel` binds them to a solver); always
numba's JIT (:mod:`fluid.compiled`).  Each one runs the serial kernel's own loop (the range
functions of the kernel modules) over chunks of particles, in parallel:

- pair loops: the real pairs are listed by the rank of their left particle, so a chunk of
  consecutive ranks owns a contiguous run of pairs (``chunk_pairs[c]`` .. ``chunk_pairs[c+1]``)
  that writes only into its own ranks and the next chunk's, as long as every chunk is wider than
  the longest neighbour span (:class:`fluid.verlet_list.VerletPairList` makes the chunks so).
  The even chunks run at the same time, then the odd ones (two colours: no two threads write the
  same particle), then the ghost pairs alone.  Near an odd chunk's first ranks the sums are
  added in another order than the serial loop's: equal to round-off (tested);
- particle loops split the particles into the same chunks; reductions (the time step, the first
  particle that is not physical) are combined in chunk order, exactly as the serial loop finds
  them.

The pair list's kernel is in :mod:`fluid.parallel_pairs`, the conservative energy step's in
:mod:`fluid.parallel_conservative`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .arrays import BoolArray, FloatArray, IntArray
from .core_kernels import (
    copy_to_ghosts,
    density_pairs,
    equation_of_state_in,
    pressure_and_viscosity_pairs,
    self_density,
)
from .effect_kernels import mirror_range, smoothing_length_floor
from .step_kernels import largest as serial_largest
from .step_kernels import rk_update, step_from_limits, step_limits_in


@njit(cache=True, parallel=True, error_model="numpy")
def summation_density(
    rho: FloatArray,
    m: FloatArray,
    h: FloatArray,
    ghost_src: IntArray,
    n_real: int,
    n_total: int,
    kernel_id: int,
    pair_h_id: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_w: FloatArray,
    n_pairs: int,
    chunk_ranks: IntArray,
    chunk_pairs: IntArray,
) -> None:
    """:func:`fluid.core_kernels.summation_density`: the self terms by chunks of particles, the
    pairs by chunks of pairs (two colours)."""
    for c in prange(chunk_ranks.size - 1):
        first, last = chunk_ranks[c], chunk_ranks[c + 1]
        self_density(rho[first:last], m[first:last], h[first:last], kernel_id, pair_h_id)
    n_chunks = chunk_pairs.size - 1
    for colour in range(2):
        for c in prange((n_chunks - colour + 1) // 2):
            k = 2 * c + colour
            density_pairs(rho, m, n_real, pair_i, pair_j, pair_w, chunk_pairs[k], chunk_pairs[k + 1])
    density_pairs(rho, m, n_real, pair_i, pair_j, pair_w, chunk_pairs[n_chunks], n_pairs)
    copy_to_ghosts(rho, ghost_src, n_real, n_total)


@njit(cache=True, parallel=True, error_model="numpy")
def equation_of_state(
    rho: FloatArray,
    e: FloatArray,
    gamma: float,
    ghost_src: IntArray,
    n_real: int,
    n_total: int,
    p: FloatArray,
    c: FloatArray,
    signal: FloatArray,
    p_over_rho2: FloatArray,
    chunk_ranks: IntArray,
) -> None:
    """:func:`fluid.core_kernels.equation_of_state` by chunks of particles (ghosts alone)."""
    for g in range(n_total - n_real):
        e[n_real + g] = e[ghost_src[g]]
    for k in prange(chunk_ranks.size - 1):
        equation_of_state_in(rho, e, gamma, p, c, signal, p_over_rho2, chunk_ranks[k], chunk_ranks[k + 1])
    equation_of_state_in(rho, e, gamma, p, c, signal, p_over_rho2, n_real, n_total)


@njit(cache=True, parallel=True, error_model="numpy")
def pressure_and_artificial_viscosity(
    acc: FloatArray,
    dedt: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    v: FloatArray,
    rho: FloatArray,
    c: FloatArray,
    h: FloatArray,
    p_over_rho2: FloatArray,
    own_share: float,
    n_real: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_gw: FloatArray,
    n_pairs: int,
    pair_h_id: int,
    a: float,
    b: float,
    phi_factor: float,
    ghost_side: IntArray,
    wall_force: FloatArray,
    wall_power: FloatArray,
    pair_ea: FloatArray,
    pair_eb: FloatArray,
    chunk_ranks: IntArray,
    chunk_pairs: IntArray,
) -> None:
    """:func:`fluid.core_kernels.pressure_and_artificial_viscosity` by chunks of pairs."""
    for chunk in prange(chunk_ranks.size - 1):  # (c is the sound speed)
        first, last = chunk_ranks[chunk], chunk_ranks[chunk + 1]
        acc[first:last] = 0.0
        dedt[first:last] = 0.0
    wall_force[:] = 0.0
    wall_power[:] = 0.0
    n_chunks = chunk_pairs.size - 1
    for colour in range(2):
        for cc in prange((n_chunks - colour + 1) // 2):
            k = 2 * cc + colour
            pressure_and_viscosity_pairs(
                acc,
                dedt,
                signal,
                m,
                v,
                rho,
                c,
                h,
                p_over_rho2,
                own_share,
                n_real,
                pair_i,
                pair_j,
                pair_dx,
                pair_gw,
                chunk_pairs[k],
                chunk_pairs[k + 1],
                pair_h_id,
                a,
                b,
                phi_factor,
                ghost_side,
                wall_force,
                wall_power,
                pair_ea,
                pair_eb,
            )
    pressure_and_viscosity_pairs(
        acc,
        dedt,
        signal,
        m,
        v,
        rho,
        c,
        h,
        p_over_rho2,
        own_share,
        n_real,
        pair_i,
        pair_j,
        pair_dx,
        pair_gw,
        chunk_pairs[n_chunks],
        n_pairs,
        pair_h_id,
        a,
        b,
        phi_factor,
        ghost_side,
        wall_force,
        wall_power,
        pair_ea,
        pair_eb,
    )


@njit(cache=True, parallel=True)
def rk_stage(
    alpha: float,
    beta_dt: float,
    n: int,
    x0: FloatArray,
    v0: FloatArray,
    e0: FloatArray,
    rho0: FloatArray,
    x: FloatArray,
    v: FloatArray,
    e: FloatArray,
    rho: FloatArray,
    acc: FloatArray,
    dedt: FloatArray,
    drho: FloatArray,
    integrate_rho: bool,
    save_start: bool,
    weight_dt: float,
    wall_force: FloatArray,
    wall_power: FloatArray,
    wall_impulse: FloatArray,
    wall_work: FloatArray,
    check: bool,
    check_energy: bool,
    chunk_ranks: IntArray,
) -> int:
    """:func:`fluid.step_kernels.rk_stage` by chunks of particles; the same first bad particle."""
    for side in range(2):
        wall_impulse[side] += weight_dt * wall_force[side]
        wall_work[side] += weight_dt * wall_power[side]
    n_chunks = chunk_ranks.size - 1
    bad = np.empty(n_chunks, dtype=np.int64)
    bad_rho = np.empty(n_chunks, dtype=np.int64)
    for c in prange(n_chunks):
        bad[c], bad_rho[c] = rk_update(
            alpha,
            beta_dt,
            chunk_ranks[c],
            chunk_ranks[c + 1],
            x0,
            v0,
            e0,
            rho0,
            x,
            v,
            e,
            rho,
            acc,
            dedt,
            drho,
            integrate_rho,
            save_start,
            check,
            check_energy,
        )
    first = first_found(bad)
    return first if first >= 0 else first_found(bad_rho)


@njit(cache=True)
def first_found(per_chunk: IntArray) -> int:
    """The first chunk's result that is >= 0 (chunks in order), else -1."""
    for c in range(per_chunk.size):
        if per_chunk[c] >= 0:
            return per_chunk[c]
    return -1


@njit(cache=True, parallel=True)
def time_step(
    h: FloatArray,
    signal: FloatArray,
    force_signal: FloatArray,
    force_limited: bool,
    e: FloatArray,
    dedt: FloatArray,
    n_real: int,
    courant: float,
    force_factor: float,
    energy_factor: float,
    chunk_ranks: IntArray,
) -> tuple[float, int, int]:
    """:func:`fluid.step_kernels.time_step` by chunks; the minima combined in chunk order (the
    same step and particle)."""
    n_chunks = chunk_ranks.size - 1
    limits = np.empty((n_chunks, 6))
    for c in prange(n_chunks):
        cfl, i_cfl, force, i_force, energy, i_energy = step_limits_in(
            h, signal, force_signal, force_limited, e, dedt, chunk_ranks[c], chunk_ranks[c + 1]
        )
        limits[c, 0], limits[c, 1], limits[c, 2] = cfl, i_cfl, force
        limits[c, 3], limits[c, 4], limits[c, 5] = i_force, energy, i_energy
    best = limits[0].copy()
    for c in range(1, n_chunks):
        for q in range(0, 6, 2):
            if limits[c, q] < best[q]:
                best[q] = limits[c, q]
                best[q + 1] = limits[c, q + 1]
    return step_from_limits(
        best[0],
        np.int64(best[1]),
        best[2],
        np.int64(best[3]),
        best[4],
        np.int64(best[5]),
        courant,
        force_factor,
        energy_factor,
    )


@njit(cache=True, parallel=True)
def variable_smoothing_length(
    h: FloatArray, h0: FloatArray, rho0: FloatArray, rho: FloatArray, min_ratio: float, chunk_ranks: IntArray
) -> None:
    """:func:`fluid.effect_kernels.variable_smoothing_length` in 1D by chunks of particles."""
    for c in prange(chunk_ranks.size - 1):
        first, last = chunk_ranks[c], chunk_ranks[c + 1]
        smoothing_length_1d(h[first:last], h0[first:last], rho0[first:last], rho[first:last])
        if min_ratio > 0.0:
            smoothing_length_floor(h[first:last], h0[first:last], last - first, min_ratio)


@njit(cache=True)
def smoothing_length_1d(h: FloatArray, h0: FloatArray, rho0: FloatArray, rho: FloatArray) -> None:
    """h = h0 rho0 / rho, eq. (24) in 1D, on views (a loop from 0 vectorises)."""
    for i in range(h.size):
        h[i] = h0[i] * rho0[i] / rho[i]


@njit(cache=True, parallel=True)
def make_mirror_ghosts(
    x: FloatArray,
    v: FloatArray,
    m: FloatArray,
    e: FloatArray,
    h: FloatArray,
    rho: FloatArray,
    n_real: int,
    wall_x: FloatArray,
    wall_v: FloatArray,
    wall_active: BoolArray,
    reach: float,
    ghost_src: IntArray,
    ghost_side: IntArray,
    chunk_ranks: IntArray,
) -> int:
    """:func:`fluid.effect_kernels.make_mirror_ghosts` by chunks of particles: the chunks' extents
    in parallel, then the serial loop over the chunks that reach into a wall's ``reach`` only (the
    same ghosts in the same order)."""
    n_chunks = chunk_ranks.size - 1
    lowest = np.empty(n_chunks)
    highest = np.empty(n_chunks)
    for c in prange(n_chunks):
        first, last = chunk_ranks[c], chunk_ranks[c + 1]
        lowest[c] = x[first:last].min()
        highest[c] = x[first:last].max()
    g = 0
    for side in range(2):
        if not wall_active[side]:
            continue
        for c in range(n_chunks):
            d = lowest[c] - wall_x[0] if side == 0 else wall_x[1] - highest[c]
            if d < reach:
                g = mirror_range(
                    x,
                    v,
                    m,
                    e,
                    h,
                    rho,
                    n_real,
                    wall_x,
                    wall_v,
                    side,
                    reach,
                    ghost_src,
                    ghost_side,
                    chunk_ranks[c],
                    chunk_ranks[c + 1],
                    g,
                )
    if g > ghost_src.shape[0]:
        return -g
    return g


@njit(cache=True, parallel=True)
def largest(values: FloatArray, n: int, chunk_ranks: IntArray) -> float:
    """:func:`fluid.step_kernels.largest` of ``values[:n_real]`` by chunks of particles."""
    n_chunks = chunk_ranks.size - 1
    tops = np.empty(n_chunks)
    for c in prange(n_chunks):
        tops[c] = serial_largest(values[chunk_ranks[c] :], chunk_ranks[c + 1] - chunk_ranks[c])
    return tops.max()
