"""Compiled kernels of the planar solver's per-particle steps (the pair loops are in
:mod:`fluid.planar.pair_kernels`): the wall's pressure push, the Runge–Kutta stage, the periodic
wrap, the particle nearest to a wall.

Array conventions (those of :mod:`fluid.core_kernels`, in the plane): particles
``0 .. n_real-1`` are real, ``n_real .. n_total-1`` ghosts; ghost ``n_real + g`` is the mirror of
real particle ``ghost_src[g]`` across wall ``ghost_wall[g]`` (and, for a corner ghost, then
across ``ghost_wall2[g]``, else -1).  ``walls[w] = (px, py, nx, ny, vn)``: a point of the wall,
its unit normal into the gas and its velocity along it.  Pair terms add into the rates of real
particles; a pair with a ghost instead adds what it gives the real particle to the wall's
``wall_force[w]`` (momentum per unit time and depth, on the gas) and ``wall_power[w]`` (energy
per unit time and depth), which is what the wall exchanges with the gas.  A corner ghost's share
goes to its two walls in proportion to the squares of the pair force's normal components
(exact for perpendicular walls, the only ones that get corner ghosts).
"""

from __future__ import annotations

import math

from numba import njit

from ..arrays import FloatArray, Int32Array, IntArray


@njit(cache=True)
def ghost_pressure_push(
    m: FloatArray,
    rho: FloatArray,
    p_over_rho2: FloatArray,
    n_real: int,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_f: FloatArray,
    n_pairs: int,
    ghost_wall: IntArray,
    ghost_wall2: IntArray,
    walls: FloatArray,
    wall: int,
) -> tuple[float, float]:
    """``(push, unit_push)``: the normal push of the pressure term of (21) of wall ``wall``'s
    ghosts on the gas, sum m_i m_g (p_i/rho_i^2 + p_g/rho_g^2) |f| (x_ig . n), and the same with
    p = 1 (per unit depth)."""
    push = 0.0
    unit = 0.0
    nx = walls[wall, 2]
    ny = walls[wall, 3]
    for k in range(n_pairs):
        g = pair_j[k] - n_real
        if g < 0 or (ghost_wall[g] != wall and ghost_wall2[g] != wall):
            continue
        i = pair_i[k]
        j = pair_j[k]
        weight = m[i] * m[j] * abs(pair_f[k]) * abs(pair_dx[k] * nx + pair_dy[k] * ny)
        push += weight * (p_over_rho2[i] + p_over_rho2[j])
        unit += weight * (1.0 / (rho[i] * rho[i]) + 1.0 / (rho[j] * rho[j]))
    return push, unit


@njit(cache=True)
def rk_stage(
    alpha: float,
    beta_dt: float,
    n: int,
    start: FloatArray,
    x: FloatArray,
    y: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    e: FloatArray,
    ax: FloatArray,
    ay: FloatArray,
    dedt: FloatArray,
    save_start: bool,
    weight_dt: float,
    wall_force: FloatArray,
    wall_power: FloatArray,
    wall_impulse: FloatArray,
    wall_work: FloatArray,
    check: bool,
) -> int:
    """One Shu–Osher stage in place on (x, y, vx, vy, e); ``start[0..4]`` holds U(n), copied
    there by the first stage (``save_start``).  The stage's wall force and power are added to
    the step's impulse and work with ``weight_dt`` = b_k dt.  With ``check`` (the last stage)
    returns the first particle whose new state is not physical (not finite, e <= 0), else -1.
    """
    for w in range(wall_power.shape[0]):
        wall_impulse[w, 0] += weight_dt * wall_force[w, 0]
        wall_impulse[w, 1] += weight_dt * wall_force[w, 1]
        wall_work[w] += weight_dt * wall_power[w]
    return rk_in(alpha, beta_dt, 0, n, start, x, y, vx, vy, e, ax, ay, dedt, save_start, check)


@njit(cache=True)
def rk_in(
    alpha: float,
    beta_dt: float,
    first: int,
    last: int,
    start: FloatArray,
    x: FloatArray,
    y: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    e: FloatArray,
    ax: FloatArray,
    ay: FloatArray,
    dedt: FloatArray,
    save_start: bool,
    check: bool,
) -> int:
    """The particle update of :func:`rk_stage` for the particles ``first .. last-1``."""
    keep = 1.0 - alpha
    bad = -1
    for i in range(first, last):
        if save_start:
            start[0, i] = x[i]
            start[1, i] = y[i]
            start[2, i] = vx[i]
            start[3, i] = vy[i]
            start[4, i] = e[i]
        x[i] = alpha * start[0, i] + keep * x[i] + beta_dt * vx[i]
        y[i] = alpha * start[1, i] + keep * y[i] + beta_dt * vy[i]
        vx[i] = alpha * start[2, i] + keep * vx[i] + beta_dt * ax[i]
        vy[i] = alpha * start[3, i] + keep * vy[i] + beta_dt * ay[i]
        e[i] = alpha * start[4, i] + keep * e[i] + beta_dt * dedt[i]
        if (
            check
            and bad < 0
            and not (
                math.isfinite(x[i])
                and math.isfinite(y[i])
                and math.isfinite(vx[i])
                and math.isfinite(vy[i])
                and e[i] > 0.0
                and e[i] < math.inf
            )
        ):
            bad = i
    return bad


@njit(cache=True)
def wrap_positions(x: FloatArray, y: FloatArray, n: int, low: FloatArray, period: FloatArray) -> None:
    """Bring every real particle back into the periodic directions' [low, low + period)."""
    for i in range(n):
        if period[0] > 0.0:
            x[i] = low[0] + (x[i] - low[0]) % period[0]
        if period[1] > 0.0:
            y[i] = low[1] + (y[i] - low[1]) % period[1]


@njit(cache=True)
def nearest_to_wall(
    x: FloatArray, y: FloatArray, vx: FloatArray, vy: FloatArray, n_real: int, walls: FloatArray, w: int
) -> tuple[int, float, float]:
    """``(i, gap, speed)``: the real particle nearest to wall ``w``, its distance into the gas
    (negative when beyond the wall) and its velocity along the wall's normal."""
    px, py, nx, ny = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
    best = 0
    gap = math.inf
    for i in range(n_real):
        d = (x[i] - px) * nx + (y[i] - py) * ny
        if d < gap:
            gap = d
            best = i
    return best, gap, vx[best] * nx + vy[best] * ny
