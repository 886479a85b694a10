"""Compiled pair loops of the planar solver: summation density (10) and the pressure term's
pass (momentum (21), Monaghan's viscosity (17)–(19), the energy equation, heat conduction).
Each is a loop over a range of pairs (``*_in``), which the serial kernel runs over every pair
and :mod:`fluid.planar.threads` over chunks.  Conventions in :mod:`fluid.planar.kernels`.
"""

from __future__ import annotations

import math

from numba import njit

from ..arrays import FloatArray, Int32Array, IntArray
from ..kernels import kernel_w_dw
from ..neighbours import pair_smoothing_length


@njit(cache=True)
def add_wall_load(
    g: int,
    fx: float,
    fy: float,
    power: float,
    ghost_wall: IntArray,
    ghost_wall2: IntArray,
    walls: FloatArray,
    wall_force: FloatArray,
    wall_power: FloatArray,
) -> None:
    """Give the force (fx, fy) and power a ghost pair exerts on its real particle to the ghost's
    wall(s)."""
    a = ghost_wall[g]
    b = ghost_wall2[g]
    if b < 0:
        wall_force[a, 0] += fx
        wall_force[a, 1] += fy
        wall_power[a] += power
        return
    fa = fx * walls[a, 2] + fy * walls[a, 3]
    fb = fx * walls[b, 2] + fy * walls[b, 3]
    total = fa * fa + fb * fb
    share = fa * fa / total if total > 0.0 else 0.5
    wall_force[a, 0] += fa * walls[a, 2]
    wall_force[a, 1] += fa * walls[a, 3]
    wall_force[b, 0] += fb * walls[b, 2]
    wall_force[b, 1] += fb * walls[b, 3]
    wall_power[a] += share * power
    wall_power[b] += (1.0 - share) * power


@njit(cache=True, error_model="numpy")
def summation_density(
    rho: FloatArray,
    m: FloatArray,
    h: FloatArray,
    ghost_src: IntArray,
    n_real: int,
    n_total: int,
    kernel_id: int,
    pair_h_id: int,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_w: FloatArray,
    n_pairs: int,
) -> None:
    """Density by summation, eq. (10), with the self term W(0, h_ii) = W(0, 1)/h_ii^2; ghosts
    get their sources' density."""
    self_density(rho, m, h, kernel_id, pair_h_id, 0, n_real)
    density_in(rho, m, n_real, pair_i, pair_j, pair_w, 0, n_pairs)
    for g in range(n_total - n_real):
        rho[n_real + g] = rho[ghost_src[g]]


@njit(cache=True, error_model="numpy")
def self_density(
    rho: FloatArray, m: FloatArray, h: FloatArray, kernel_id: int, pair_h_id: int, first: int, last: int
) -> None:
    """The self terms of (10) of the particles ``first .. last-1``."""
    w0, _ = kernel_w_dw(kernel_id, 0.0, 1.0, 2)
    for i in range(first, last):
        hii = pair_smoothing_length(pair_h_id, h[i], h[i])
        rho[i] = m[i] * w0 / (hii * hii)


@njit(cache=True, error_model="numpy")
def density_in(
    rho: FloatArray, m: FloatArray, n_real: int, pair_i: Int32Array, pair_j: Int32Array, pair_w: FloatArray,
    first: int, last: int,
) -> None:  # fmt: skip
    """The pair terms of (10) of the pairs ``first .. last-1``."""
    for k in range(first, last):
        i = pair_i[k]
        j = pair_j[k]
        w = pair_w[k]
        rho[i] += m[j] * w
        if j < n_real:
            rho[j] += m[i] * w


@njit(cache=True, error_model="numpy")
def pair_rates(
    ax: FloatArray,
    ay: FloatArray,
    dedt: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    rho: FloatArray,
    c: FloatArray,
    h: FloatArray,
    e: FloatArray,
    p: FloatArray,
    p_over_rho2: FloatArray,
    own_share: float,
    n_real: int,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_f: FloatArray,
    n_pairs: int,
    pair_h_id: int,
    viscous: bool,
    a: float,
    b: float,
    phi_factor: float,
    conduct: bool,
    alpha: float,
    alpha_pressure: float,
    conduction_rate: FloatArray,
    ghost_wall: IntArray,
    ghost_wall2: IntArray,
    walls: FloatArray,
    wall_force: FloatArray,
    wall_power: FloatArray,
) -> None:
    """Momentum (21) with sigma = -p and the energy equation, with Monaghan's artificial
    viscosity (17)–(19) when ``viscous`` and artificial heat conduction when ``conduct``, in one
    pass over the pairs.

    dv_i/dt = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Theta_ij) grad_i W_ij,
    de_i/dt = sum_j m_j (s p_i/rho_i^2 + (1 - s) p_j/rho_j^2 + Theta_ij/2) v_ij . grad_i W_ij
    with s = ``own_share`` (:mod:`fluid.energy`), Theta_ij = (-a cbar phi + b phi^2)/rhobar for
    approaching pairs, phi = h_ij v_ij . x_ij / (r^2 + (phi_factor h_ij)^2).  The signal speed
    of the CFL condition (26) becomes c_i (1 + 0.6 a) + 0.6 b max_j |phi_ij|.  The conduction
    (Monaghan 1997; Price 2008) is the planar form of
    :func:`fluid.effect_kernels.artificial_conduction`: de_i/dt += sum_j m_j (v_sig,ij /
    rhobar_ij) (e_i - e_j) dW/dr with v_sig,ij = alpha max(0, -v_ij . x_ij / r) +
    alpha_pressure sqrt(|p_i - p_j| / rhobar_ij) (its ghost pairs cancel over a wall: an
    adiabatic wall).  Its stability limit: ``conduction_rate[i]`` = lambda_i = sum_j m_j
    v_sig,ij |dW/dr| / rhobar_ij, the weight of e_i in its own rate: a forward-Euler step of
    dt <= 1 / max lambda makes each new e_i a convex combination of the old e's (no new
    extremum), and so do the SSP Runge–Kutta methods, whose stages are such steps (their SSP
    coefficient is 1).  Sets (not adds) the rates and the wall loads.
    """
    reset_rates(ax, ay, dedt, conduction_rate, conduct, 0, n_real)
    wall_force[:, :] = 0.0
    wall_power[:] = 0.0
    pair_rates_in(
        ax, ay, dedt, signal, m, vx, vy, rho, c, h, e, p, p_over_rho2, own_share, n_real, pair_i, pair_j,
        pair_dx, pair_dy, pair_f, pair_h_id, viscous, a, b, phi_factor, conduct, alpha, alpha_pressure,
        conduction_rate, ghost_wall, ghost_wall2, walls, wall_force, wall_power, 0, n_pairs,
    )  # fmt: skip


@njit(cache=True)
def reset_rates(
    ax: FloatArray, ay: FloatArray, dedt: FloatArray, conduction_rate: FloatArray, conduct: bool, first: int, last: int
) -> None:
    """Zero the rates (and the conduction's rate) of the particles ``first .. last-1``."""
    for i in range(first, last):
        ax[i] = 0.0
        ay[i] = 0.0
        dedt[i] = 0.0
        if conduct:
            conduction_rate[i] = 0.0


@njit(cache=True, error_model="numpy")
def pair_rates_in(
    ax: FloatArray,
    ay: FloatArray,
    dedt: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    rho: FloatArray,
    c: FloatArray,
    h: FloatArray,
    e: FloatArray,
    p: FloatArray,
    p_over_rho2: FloatArray,
    own_share: float,
    n_real: int,
    pair_i: Int32Array,
    pair_j: Int32Array,
    pair_dx: FloatArray,
    pair_dy: FloatArray,
    pair_f: FloatArray,
    pair_h_id: int,
    viscous: bool,
    a: float,
    b: float,
    phi_factor: float,
    conduct: bool,
    alpha: float,
    alpha_pressure: float,
    conduction_rate: FloatArray,
    ghost_wall: IntArray,
    ghost_wall2: IntArray,
    walls: FloatArray,
    wall_force: FloatArray,
    wall_power: FloatArray,
    first: int,
    last: int,
) -> None:
    """The pairs ``first .. last-1`` of :func:`pair_rates`, added into the rates (and, for ghost
    pairs, the wall loads) of their particles."""
    sound_factor = 1.0 + 0.6 * a
    other_share = 1.0 - own_share
    # a run of pairs with the same i (the pair list's order) sums i's rates in registers and
    # adds them at the run's end: no store and reload of ax[i] ... per pair
    i = -1
    vxi = vyi = pi = ci = rhoi = hi = mi = ei = pri = 0.0
    sum_ax = sum_ay = sum_de = sum_rate = top = 0.0
    for k in range(first, last + 1):
        if k == last or pair_i[k] != i:
            if i >= 0:
                ax[i] += sum_ax
                ay[i] += sum_ay
                dedt[i] += sum_de
                if conduct:
                    conduction_rate[i] += sum_rate
                signal[i] = max(signal[i], top)
            if k == last:
                break
            i = pair_i[k]
            vxi, vyi, pi, ci, rhoi, hi, mi, ei, pri = vx[i], vy[i], p_over_rho2[i], c[i], rho[i], h[i], m[i], e[i], p[i]
            sum_ax = sum_ay = sum_de = sum_rate = top = 0.0
        j = pair_j[k]
        dx = pair_dx[k]
        dy = pair_dy[k]
        vr = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy
        pj = p_over_rho2[j]
        mj = m[j]
        stress = pi + pj
        share_i = own_share * pi + other_share * pj
        if viscous and vr < 0.0:  # approaching: eqs. (17)-(18)
            hij = pair_smoothing_length(pair_h_id, hi, h[j])
            eta = phi_factor * hij
            phi = hij * vr / (dx * dx + dy * dy + eta * eta)
            theta = (-a * 0.5 * (ci + c[j]) * phi + b * phi * phi) / (0.5 * (rhoi + rho[j]))
            stress += theta
            share_i += 0.5 * theta
            top = max(top, ci * sound_factor - 0.6 * b * phi)
            if j < n_real:
                signal[j] = max(signal[j], c[j] * sound_factor - 0.6 * b * phi)
        f = pair_f[k]
        if conduct:
            rhobar = 0.5 * (rhoi + rho[j])
            r = math.sqrt(dx * dx + dy * dy)
            vsig = alpha * -vr / r if vr < 0.0 else 0.0
            if alpha_pressure > 0.0:
                vsig += alpha_pressure * math.sqrt(abs(pri - p[j]) / rhobar)
            if vsig > 0.0:
                weight = vsig / rhobar * f * r  # <= 0: dW/dr of a kernel falling with r
                flux = weight * (ei - e[j])
                sum_de += mj * flux
                sum_rate -= mj * weight
                if j < n_real:
                    dedt[j] -= mi * flux
                    conduction_rate[j] -= mi * weight
        push = stress * f
        coefficient_i = mj * share_i * f
        sum_ax -= mj * push * dx
        sum_ay -= mj * push * dy
        sum_de += coefficient_i * vr
        if j < n_real:
            coefficient_j = mi * (stress - share_i) * f
            ax[j] += mi * push * dx
            ay[j] += mi * push * dy
            dedt[j] += coefficient_j * vr
        else:
            fx = -mi * mj * push * dx
            fy = -mi * mj * push * dy
            power = fx * vxi + fy * vyi + mi * coefficient_i * vr
            add_wall_load(j - n_real, fx, fy, power, ghost_wall, ghost_wall2, walls, wall_force, wall_power)
