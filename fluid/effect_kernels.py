"""Compiled kernels of the optional effects (array conventions in :mod:`fluid.core_kernels`)."""

from __future__ import annotations

import math

from numba import njit

from .arrays import BoolArray, FloatArray, IntArray
from .kernel_functions import kernel_w_dw

#: fraction of r0 by which the repulsion's contact limit lets an approaching particle move per
#: unit Courant factor and step (see :func:`wall_repulsion`)
APPROACH = 0.1


@njit(cache=True)
def artificial_viscosity(
    acc: FloatArray,
    dedt: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    v: FloatArray,
    rho: FloatArray,
    c: FloatArray,
    h: FloatArray,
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
) -> None:
    """Monaghan's artificial viscosity, eqs. (17)–(19), added to (21) and (22).

    Theta_ij = (-a cbar_ij phi_ij + b phi_ij^2) / rhobar_ij for approaching pairs, with
    phi_ij = h_ij v_ij x_ij / (x_ij^2 + (phi_factor h_ij)^2).  Theta enters like p/rho^2
    (as in (22)): dv_i/dt -= sum_j m_j Theta_ij dW/dx_i, de_i/dt += 1/2 sum_j m_j Theta_ij
    v_ij dW/dx_i.  The per-particle signal speed for the CFL step becomes
    c_i (1 + 0.6 a) + 0.6 b max_j |phi_ij| (Monaghan 1992, ref. [1]).  Adds the pairs' energy
    coefficients to ``pair_ea`` / ``pair_eb`` (:mod:`fluid.conservative_step`).
    """
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        dx = pair_dx[k]
        vij = v[i] - v[j]
        vx = vij * dx
        if vx >= 0.0:
            continue
        hi = h[i]
        hj = h[j]
        if pair_h_id == 0:
            hij = 0.5 * (hi + hj)
        elif pair_h_id == 1:
            hij = hi * hj / (hi + hj)
        else:
            hij = 2.0 * hi * hj / (hi + hj)
        eta = phi_factor * hij
        phi = hij * vx / (dx * dx + eta * eta)
        cbar = 0.5 * (c[i] + c[j])
        theta = (-a * cbar * phi + b * phi * phi) / (0.5 * (rho[i] + rho[j]))
        f = theta * pair_gw[k]
        de = 0.5 * f * vij
        acc[i] -= m[j] * f
        dedt[i] += m[j] * de
        pair_ea[k] += 0.5 * m[j] * f
        sig_i = c[i] * (1.0 + 0.6 * a) - 0.6 * b * phi
        if sig_i > signal[i]:
            signal[i] = sig_i
        if j < n_real:
            acc[j] += m[i] * f
            dedt[j] += m[i] * de
            pair_eb[k] += 0.5 * m[i] * f
            sig_j = c[j] * (1.0 + 0.6 * a) - 0.6 * b * phi
            if sig_j > signal[j]:
                signal[j] = sig_j
        else:
            pair_eb[k] -= 0.5 * m[j] * f
            side = ghost_side[j - n_real]
            force = -m[i] * m[j] * f
            wall_force[side] += force
            wall_power[side] += force * v[i] + m[i] * m[j] * de


@njit(cache=True)
def strain_rate(
    eps: FloatArray,
    m: FloatArray,
    v: FloatArray,
    rho: FloatArray,
    n_real: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_gw: FloatArray,
    n_pairs: int,
    ghost_src: IntArray,
    n_total: int,
) -> None:
    """1D deformation rate, eq. (16): eps_i = 4/3 sum_j (m_j/rho_j) v_ji dW_ij/dx_i.

    In 1D the three terms of (16) reduce to (2 - 2/3) du/dx.  Ghost values are copied from
    their sources afterwards (the mirrored velocity field has the same gradient).
    """
    for i in range(n_real):
        eps[i] = 0.0
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        vji_gw = (v[j] - v[i]) * pair_gw[k]
        eps[i] += m[j] / rho[j] * vji_gw
        if j < n_real:
            eps[j] += m[i] / rho[i] * vji_gw
    for i in range(n_real):
        eps[i] *= 4.0 / 3.0
    for g in range(n_total - n_real):
        eps[n_real + g] = eps[ghost_src[g]]


@njit(cache=True)
def viscous_stress(
    acc: FloatArray,
    dedt: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    v: FloatArray,
    rho: FloatArray,
    h: FloatArray,
    eps: FloatArray,
    mu: float,
    n_real: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_gw: FloatArray,
    n_pairs: int,
    ghost_side: IntArray,
    wall_force: FloatArray,
    wall_power: FloatArray,
    pair_ea: FloatArray,
    pair_eb: FloatArray,
) -> None:
    """Navier–Stokes viscous term of (15) with S_i = mu eps_i, and its work in (22).

    dv_i/dt += sum_j m_j (S_i/rho_i^2 + S_j/rho_j^2) dW/dx_i and
    de_i/dt -= 1/2 sum_j m_j (S_i/rho_i^2 + S_j/rho_j^2) v_ij dW/dx_i: the same pairwise
    symmetric form as the pressure term, so total energy is conserved exactly and the heating
    tends to (4/3) mu (du/dx)^2 / rho, the uniaxial value of (22)'s mu/(2 rho) eps:eps (the
    xx component alone would give 8/9 of it and would not conserve energy).
    Diffusive stability enters the signal speed as c_i + (8/3) mu / (rho_i h_i).  Adds the
    pairs' energy coefficients to ``pair_ea`` / ``pair_eb`` (:mod:`fluid.conservative_step`).
    """
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        sij = mu * (eps[i] / (rho[i] * rho[i]) + eps[j] / (rho[j] * rho[j]))
        f = sij * pair_gw[k]
        de = -0.5 * f * (v[i] - v[j])
        acc[i] += m[j] * f
        dedt[i] += m[j] * de
        pair_ea[k] -= 0.5 * m[j] * f
        if j < n_real:
            acc[j] -= m[i] * f
            dedt[j] += m[i] * de
            pair_eb[k] -= 0.5 * m[i] * f
        else:
            pair_eb[k] += 0.5 * m[j] * f
            side = ghost_side[j - n_real]
            force = m[i] * m[j] * f
            wall_force[side] += force
            wall_power[side] += force * v[i] + m[i] * m[j] * de
    for i in range(n_real):
        signal[i] += (8.0 / 3.0) * mu / (rho[i] * h[i])


@njit(cache=True)
def wall_repulsion(
    acc: FloatArray,
    force_signal: FloatArray,
    m: FloatArray,
    x: FloatArray,
    v: FloatArray,
    h: FloatArray,
    n_real: int,
    wall_x: FloatArray,
    wall_v: FloatArray,
    wall_active: BoolArray,
    r0: FloatArray,
    strength: float,
    n1: float,
    n2: float,
    wall_force: FloatArray,
    wall_power: FloatArray,
) -> None:
    """Repulsive force of the type-1 wall particle, eq. (27), per unit mass.

    a_i = D [(r0/r)^n1 - (r0/r)^n2] x_iw / r^2 for r = |x_i - x_w| < r0 (divided by r^2, as
    Liu et al. write it), D = ``strength`` [m^2/s^2].

    Time step, two limits in the particle's force signal speed (the step is C_f h_i over it,
    C_f = ``force_step_factor``: :func:`fluid.step_kernels.time_step`): the force criterion
    dt <= C_f sqrt(h_i/|a_i|) (Monaghan's, as for a body force), zero at r = r0 where the
    force is; and, for a particle approaching the wall (relative to it) within r0 + h_i, a
    contact limit, dt <= C_f (max(r - r0, 0) + APPROACH r0)/|u_rel|: no step carries it deeper
    into the stiff spring than C_f APPROACH r0, so the force criterion sees the force grow
    (outside r0 its gap to r0 is credited: measured, the limit of the whole r0 + h band cost
    Fig. 7's rigid tube 6 % more steps than no repulsion, when the smeared shock's foot reaches
    the wall; 2 % then).  Measured: the
    former limit, the full stiffness sqrt(n1 D)/r0 for any particle inside r0, caught the
    particle next to a wall at rest, which starts at r0 less round-off, and multiplied the steps
    of every scene by 2.3; the force criterion alone let a piston driven in at Mach 2 push the
    first particle 0.33 r0 into the spring in the first step (kicked to 8 times the piston speed).
    """
    for side in range(2):
        if not wall_active[side]:
            continue
        xw = wall_x[side]
        vw = wall_v[side]
        r0s = r0[side]
        for i in range(n_real):
            dx = x[i] - xw
            r = abs(dx)
            if r >= r0s + h[i] or r == 0.0:
                continue
            approach = -(v[i] - vw) * dx / r  # > 0: towards the wall
            if approach > 0.0:  # it may close its gap to r0 and then APPROACH r0 of the spring
                sig = approach * h[i] / (max(r - r0s, 0.0) + APPROACH * r0s)
                if sig > force_signal[i]:
                    force_signal[i] = sig
            if r >= r0s:
                continue
            q = r0s / r
            a = strength * (q**n1 - q**n2) * dx / (r * r)
            acc[i] += a
            wall_force[side] += m[i] * a
            wall_power[side] += m[i] * a * v[i]
            sig = math.sqrt(h[i] * abs(a))
            if sig > force_signal[i]:
                force_signal[i] = sig


@njit(cache=True)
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
) -> int:
    """Type-2 virtual particles: mirror every real particle within ``reach`` of a wall.

    Ghost position 2 x_w - x, velocity 2 v_w - v; mass, energy, h and density copied.  Returns
    the number of ghosts written after the real particles, or ``-(needed)`` when the arrays
    are too short.
    """
    capacity = ghost_src.shape[0]
    g = 0
    for side in range(2):
        if wall_active[side]:
            g = mirror_range(
                x, v, m, e, h, rho, n_real, wall_x, wall_v, side, reach, ghost_src, ghost_side, 0, n_real, g
            )
    if g > capacity:
        return -g
    return g


@njit(cache=True)
def mirror_range(
    x: FloatArray,
    v: FloatArray,
    m: FloatArray,
    e: FloatArray,
    h: FloatArray,
    rho: FloatArray,
    n_real: int,
    wall_x: FloatArray,
    wall_v: FloatArray,
    side: int,
    reach: float,
    ghost_src: IntArray,
    ghost_side: IntArray,
    first: int,
    last: int,
    g: int,
) -> int:
    """:func:`make_mirror_ghosts` across one wall for the real particles ``first .. last-1``,
    from ghost ``g`` on (written while they fit): the ghost count after them."""
    capacity = ghost_src.shape[0]
    xw = wall_x[side]
    vw = wall_v[side]
    for i in range(first, last):
        d = x[i] - xw if side == 0 else xw - x[i]
        if d >= reach:
            continue
        if g < capacity:
            k = n_real + g
            x[k] = 2.0 * xw - x[i]
            v[k] = 2.0 * vw - v[i]
            m[k] = m[i]
            e[k] = e[i]
            h[k] = h[i]
            rho[k] = rho[i]
            ghost_src[g] = i
            ghost_side[g] = side
        g += 1
    return g


@njit(cache=True)
def variable_smoothing_length(
    h: FloatArray, h0: FloatArray, rho0: FloatArray, rho: FloatArray, n_real: int, dim: int, min_ratio: float
) -> None:
    """Smoothing length from the density, eq. (24): h = h0 (rho0/rho)^(1/d), then h >= min_ratio h0
    where ``min_ratio`` > 0."""
    if dim == 1:  # a general power costs ~20 ns per particle, as much as a pair
        for i in range(n_real):
            h[i] = h0[i] * rho0[i] / rho[i]
    else:
        for i in range(n_real):
            h[i] = h0[i] * (rho0[i] / rho[i]) ** (1.0 / dim)
    if min_ratio > 0.0:
        smoothing_length_floor(h, h0, n_real, min_ratio)


@njit(cache=True)
def smoothing_length_floor(h: FloatArray, h0: FloatArray, n_real: int, min_ratio: float) -> None:
    """h = max(h, min_ratio h0) on the first ``n_real`` particles (a NaN h stays NaN, for the
    failure checks to find)."""
    for i in range(n_real):
        floor = min_ratio * h0[i]
        if h[i] < floor:
            h[i] = floor


@njit(cache=True)
def wall_interpolation(
    values: FloatArray,
    x: FloatArray,
    m: FloatArray,
    rho: FloatArray,
    h: FloatArray,
    n_real: int,
    wall_x: float,
    kernel_id: int,
    support: float,
    limited: bool,
) -> float:
    """Value at the wall by a moving-least-squares linear fit ("diffuse approximation", §3).

    Minimises sum_j w_j (f_j - a - b xi_j)^2 over the real particles near the wall,
    xi_j = x_j - x_w, w_j = (m_j/rho_j) W(|xi_j|, h_w) with h_w the smoothing length of the
    particle nearest the wall; returns a.  Exact for fields linear in x.  Falls back to the
    nearest particle's value when fewer than two particles are in reach.  With ``limited`` the
    extrapolated a is clamped to [min_j f_j, max_j f_j] over the particles in reach (a slope
    limiter in the spirit of MUSCL: the fit may not invent a value outside the data, so positive
    data give a positive value; continuous in the data, unlike a switch to another estimate).
    """
    nearest = -1
    dmin = math.inf
    for i in range(n_real):
        d = abs(x[i] - wall_x)
        if d < dmin:
            dmin = d
            nearest = i
    hw = h[nearest]
    reach = support * hw
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    f0 = 0.0
    f1 = 0.0
    low = values[nearest]
    high = values[nearest]
    for i in range(n_real):
        xi = x[i] - wall_x
        r = abs(xi)
        if r >= reach:
            continue
        w, _ = kernel_w_dw(kernel_id, r, hw, 1)
        w *= m[i] / rho[i]
        s0 += w
        s1 += w * xi
        s2 += w * xi * xi
        f0 += w * values[i]
        f1 += w * xi * values[i]
        low = min(low, values[i])
        high = max(high, values[i])
    det = s0 * s2 - s1 * s1
    if s0 <= 0.0 or det <= 1e-12 * s0 * s2:
        return values[nearest]
    fit = (f0 * s2 - f1 * s1) / det
    if limited:
        return min(max(fit, low), high)
    return fit


@njit(cache=True)
def artificial_conduction(
    dedt: FloatArray,
    signal: FloatArray,
    m: FloatArray,
    v: FloatArray,
    e: FloatArray,
    rho: FloatArray,
    p: FloatArray,
    c: FloatArray,
    n_real: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_dx: FloatArray,
    pair_gw: FloatArray,
    n_pairs: int,
    alpha: float,
    alpha_pressure: float,
) -> None:
    """Artificial heat conduction of the specific internal energy, added to (22).

    de_i/dt += sum_j m_j (v_sig,ij / rhobar_ij) (e_i - e_j) dW/dr(|x_ij|, h_ij)   (dW/dr <= 0)

    is the conduction part of the dissipative terms of Monaghan (1997, "SPH and Riemann
    solvers") in the pairwise form of Price (2008), with the
    conduction signal speed
    v_sig,ij = alpha max(0, -v_ij . x_ij/|x_ij|) + alpha_pressure sqrt(|p_i - p_j| / rhobar_ij):
    the first term (Noh's 1987 idea: conduct where the gas is compressed; Wadsley, Veeravalli &
    Couchman 2008; Price 2012) acts in shocks and at a wall that starts to push, the second is
    Price's (2008) pressure signal, which acts across pressure jumps only.  Every pair adds
    opposite amounts to its two particles, so the internal energy is conserved; a pair with a
    mirror ghost adds only to the real particle, but the ghost pairs (i, mirror of k) and
    (k, mirror of i) have the same distance, relative velocity and density and opposite e
    differences, so their sum vanishes: an adiabatic wall.  Diffusive stability enters the
    signal speed as c_i + v_sig,ij.
    """
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        de = e[i] - e[j]
        if de == 0.0:
            continue
        dx = pair_dx[k]
        r = abs(dx)
        if r == 0.0:
            continue
        rhobar = 0.5 * (rho[i] + rho[j])
        approach = -(v[i] - v[j]) * dx / r
        vsig = alpha * approach if approach > 0.0 else 0.0
        if alpha_pressure > 0.0:
            vsig += alpha_pressure * math.sqrt(abs(p[i] - p[j]) / rhobar)
        if vsig == 0.0:
            continue
        flux = vsig * de / rhobar * (pair_gw[k] * dx / r)
        dedt[i] += m[j] * flux
        sig_i = c[i] + vsig
        if sig_i > signal[i]:
            signal[i] = sig_i
        if j < n_real:
            dedt[j] -= m[i] * flux
            sig_j = c[j] + vsig
            if sig_j > signal[j]:
                signal[j] = sig_j


@njit(cache=True)
def body_force(acc: FloatArray, force_signal: FloatArray, h: FloatArray, n_real: int, g: float) -> None:
    """Constant acceleration g along +x on every real particle, added to (21).

    The explicit step must also resolve the free fall over a smoothing length,
    dt <= C_f sqrt(h/|g|) (Monaghan 1992's force criterion), i.e. a force signal speed of at
    least sqrt(h |g|).
    """
    ag = abs(g)
    for i in range(n_real):
        acc[i] += g
        sig = math.sqrt(h[i] * ag)
        if sig > force_signal[i]:
            force_signal[i] = sig


@njit(cache=True)
def ghost_pressure_push(
    m: FloatArray,
    rho: FloatArray,
    p_over_rho2: FloatArray,
    n_real: int,
    pair_j: IntArray,
    pair_i: IntArray,
    pair_gw: FloatArray,
    n_pairs: int,
    ghost_side: IntArray,
    side: int,
) -> tuple[float, float]:
    """``(push, unit_push)``: the mirror ghosts' pressure push on the gas per unit area,
    sum w_ig (p_i/rho_i^2 + p_g/rho_g^2), and the same with p = 1, sum w_ig (1/rho_i^2 +
    1/rho_g^2), with w_ig = m_i m_g |dW_ig/dx_i|, over the ghost pairs of wall ``side``.

    The ghost pairs are the last ones of the pair list (:mod:`fluid.verlet_list`), so the loop
    runs back from the end until the first real pair.
    """
    push = 0.0
    unit_push = 0.0
    for k in range(n_pairs - 1, -1, -1):
        g = pair_j[k]
        if g < n_real:
            break
        if ghost_side[g - n_real] != side:
            continue
        i = pair_i[k]
        weight = m[i] * m[g] * abs(pair_gw[k])
        push += weight * (p_over_rho2[i] + p_over_rho2[g])
        unit_push += weight * (1.0 / (rho[i] * rho[i]) + 1.0 / (rho[g] * rho[g]))
    return push, unit_push
