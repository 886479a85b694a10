"""Compiled kernels of the planar solver's always-present terms: density, pressure force with
Monaghan's artificial viscosity, the Runge–Kutta stage.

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
    w0, _ = kernel_w_dw(kernel_id, 0.0, 1.0, 2)
    for i in range(n_real):
        hii = pair_smoothing_length(pair_h_id, h[i], h[i])
        rho[i] = m[i] * w0 / (hii * hii)
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        w = pair_w[k]
        rho[i] += m[j] * w
        if j < n_real:
            rho[j] += m[i] * w
    for g in range(n_total - n_real):
        rho[n_real + g] = rho[ghost_src[g]]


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
    v_sig,ij |dW/dr| / rhobar_ij, the weight of e_i in its own rate, so that (Gershgorin) the
    conduction's linear operator has its eigenvalues in [-2 max lambda, 0] and a step
    dt <= 1 / max lambda is within the real stability interval [-2, 0] of forward Euler and of
    the SSP Runge–Kutta methods.  Sets (not adds) the rates and the wall loads.
    """
    for i in range(n_real):
        ax[i] = 0.0
        ay[i] = 0.0
        dedt[i] = 0.0
    if conduct:
        for i in range(n_real):
            conduction_rate[i] = 0.0
    wall_force[:, :] = 0.0
    wall_power[:] = 0.0
    sound_factor = 1.0 + 0.6 * a
    other_share = 1.0 - own_share
    # a run of pairs with the same i (the pair list's order) sums i's rates in registers and
    # adds them at the run's end: no store and reload of ax[i] ... per pair
    i = -1
    vxi = vyi = pi = ci = rhoi = hi = mi = ei = pri = 0.0
    sum_ax = sum_ay = sum_de = sum_rate = top = 0.0
    for k in range(n_pairs + 1):
        if k == n_pairs or pair_i[k] != i:
            if i >= 0:
                ax[i] += sum_ax
                ay[i] += sum_ay
                dedt[i] += sum_de
                if conduct:
                    conduction_rate[i] += sum_rate
                signal[i] = max(signal[i], top)
            if k == n_pairs:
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
    keep = 1.0 - alpha
    bad = -1
    for i in range(n):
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
