"""A whole right-hand-side evaluation of the usual configuration in one compiled call.

Why: at a few thousand particles a stage's six compiled calls (smoothing length, mirror ghosts,
pair list, density, equation of state, pressure with the artificial viscosity) each cost a
microsecond or more of argument conversion and Python around them, a tenth of a step at 3204
particles and half of one at 396 (docs/measurements/fluid.md, "Performance").  This calls the
same kernels in the same order with the same arguments, so the results are the same bit for
bit; :mod:`fluid.fused_stage` decides when it applies and falls back to the separate calls when
a kernel asks for more room or the kept neighbour ranges no longer hold.
"""

from __future__ import annotations

from numba import njit

from .arrays import BoolArray, FloatArray, IntArray
from .core_kernels import equation_of_state, pressure_and_artificial_viscosity, summation_density
from .effect_kernels import make_mirror_ghosts, variable_smoothing_length
from .step_kernels import largest
from .verlet_kernels import pairs_from_kept_ranges


@njit(cache=True)
def particle_set_and_pressure(
    smoothing: bool,
    min_ratio: float,
    x: FloatArray,
    v: FloatArray,
    m: FloatArray,
    e: FloatArray,
    h: FloatArray,
    rho: FloatArray,
    h0: FloatArray,
    rho0: FloatArray,
    n_real: int,
    wall_x: FloatArray,
    wall_v: FloatArray,
    wall_active: BoolArray,
    ghost_src: IntArray,
    ghost_side: IntArray,
    order: IntArray,
    in_index_order: bool,
    right_count: IntArray,
    left_count: IntArray,
    span: IntArray,
    end_ranks: IntArray,
    kernel_id: int,
    support: float,
    pair_h_id: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_w: FloatArray,
    pair_gw: FloatArray,
    gamma: float,
    p: FloatArray,
    c: FloatArray,
    signal: FloatArray,
    p_over_rho2: FloatArray,
    acc: FloatArray,
    dedt: FloatArray,
    own_share: float,
    a: float,
    b: float,
    phi_factor: float,
    wall_force: FloatArray,
    wall_power: FloatArray,
    pair_ea: FloatArray,
    pair_eb: FloatArray,
) -> tuple[int, int]:
    """With ``smoothing``, h from the density (24) in 1D; the mirror ghosts; the pair list from
    the kept ranges; the summation density (10); the equation of state; the pressure terms of
    (21)-(22) with the artificial viscosity (17)-(19): :mod:`fluid.solver`'s stage, as its
    separate calls make it.  Returns ``(n_ghosts, n_pairs)``, or ``(-1, -1)`` when the ghost or
    the pair arrays are too short or the ranges no longer hold: then the separate calls must do
    the stage (every part before the one that stopped is repeated by them with the same result:
    h from the same density, the ghosts from the same particles)."""
    if smoothing:
        variable_smoothing_length(h, h0, rho0, rho, n_real, 1, min_ratio)
    reach = support * largest(h, n_real)
    n_ghosts = make_mirror_ghosts(x, v, m, e, h, rho, n_real, wall_x, wall_v, wall_active, reach, ghost_src, ghost_side)
    if n_ghosts < 0:
        return -1, -1
    n_total = n_real + n_ghosts
    held, n_pairs = pairs_from_kept_ranges(
        x,
        h,
        order,
        in_index_order,
        right_count,
        left_count,
        span,
        end_ranks,
        n_real,
        n_total,
        kernel_id,
        support,
        pair_h_id,
        pair_i,
        pair_j,
        pair_dx,
        pair_w,
        pair_gw,
    )
    if not held or n_pairs < 0:
        return -1, -1
    summation_density(rho, m, h, ghost_src, n_real, n_total, kernel_id, pair_h_id, pair_i, pair_j, pair_w, n_pairs)
    equation_of_state(rho, e, gamma, ghost_src, n_real, n_total, p, c, signal, p_over_rho2)
    pressure_and_artificial_viscosity(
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
    return n_ghosts, n_pairs
