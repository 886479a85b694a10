"""Compiled kernels of the always-present terms: density, equation of state, pressure force.

Array conventions (shared with :mod:`fluid.effect_kernels`): particles ``0 .. n_real-1`` are
real, ``n_real .. n_total-1`` are mirror ghosts; ``ghost_side[g]`` is the wall (0 = left,
1 = right) of ghost ``n_real + g`` and ``ghost_src[g]`` its real source particle.  Pair kernels
add into the rate arrays of real particles only; a pair with a ghost instead adds the force and
the power it exerts on the real particle to ``wall_force[side]`` / ``wall_power[side]``, which is
the momentum and energy the wall actually exchanges with the fluid.

The pressure kernels add a pair's share of particle ``i`` to local sums while consecutive pairs
have the same ``i`` (the pair list groups them) and store them once per run: measured 15 % less
time than updating the arrays at every pair, at the cost of a different summation order
(round-off).
"""

from __future__ import annotations

import math

from numba import njit

from .arrays import FloatArray, IntArray
from .kernel_functions import kernel_w_dw
from .neighbour_kernels import pair_smoothing_length

# the step kernels were defined here: callers import them from this module too
from .step_kernels import cfl_step, largest, nearest_to_wall, rk_stage, time_step  # noqa: F401


@njit(cache=True)
def copy_to_ghosts(values: FloatArray, ghost_src: IntArray, n_real: int, n_total: int) -> None:
    """Give every ghost the value of its source particle (mirrored scalars: rho, e, h, m)."""
    for g in range(n_total - n_real):
        values[n_real + g] = values[ghost_src[g]]


@njit(cache=True)
def self_kernel_unit(kernel_id: int) -> float:
    """W(0, 1) in 1D: every kernel is W(r, h) = f(r/h)/h, so the self term W(0, h) is this over
    h, one kernel evaluation per stage instead of one per particle (equal up to round-off)."""
    w0, _ = kernel_w_dw(kernel_id, 0.0, 1.0, 1)
    return w0


@njit(cache=True, error_model="numpy")  # no zero-division branch: the self-term loop vectorises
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
) -> None:
    """Density by summation, eq. (10): rho_i = sum_j m_j W_ij, including the self term; ghosts
    get their sources' density.

    The self term uses the pair rule too (h_ii), so that every W in the sum has the same
    smoothing scale; with (25) as printed h_ii = h_i / 2.
    """
    self_density(rho[:n_real], m[:n_real], h[:n_real], kernel_id, pair_h_id)
    density_pairs(rho, m, n_real, pair_i, pair_j, pair_w, 0, n_pairs)
    copy_to_ghosts(rho, ghost_src, n_real, n_total)


@njit(cache=True, error_model="numpy")  # no zero-division branch: the loop vectorises
def self_density(rho: FloatArray, m: FloatArray, h: FloatArray, kernel_id: int, pair_h_id: int) -> None:
    """rho_i = m_i W(0, h_ii), the self term of (10), over equal-length views."""
    w0_unit = self_kernel_unit(kernel_id)
    for i in range(rho.size):
        rho[i] = m[i] * (w0_unit / pair_smoothing_length(pair_h_id, h[i], h[i]))


@njit(cache=True)
def density_pairs(
    rho: FloatArray,
    m: FloatArray,
    n_real: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_w: FloatArray,
    first: int,
    last: int,
) -> None:
    """The pair sum of (10) over pairs ``first .. last-1``, added to rho of real particles (the
    pair arrays as views from 0, as every range function here: faster loops)."""
    pair_i, pair_j, pair_w = pair_i[first:last], pair_j[first:last], pair_w[first:last]
    for k in range(last - first):
        i = pair_i[k]
        j = pair_j[k]
        w = pair_w[k]
        rho[i] += m[j] * w
        if j < n_real:
            rho[j] += m[i] * w


@njit(cache=True, error_model="numpy")
def shepard_normalise(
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
    norm: FloatArray,
) -> None:
    """Normalised density, eq. (14): divide the summation (10) by sum_j (m_j/rho_j) W_ij.

    ``rho`` holds the summation density of real particles and ghosts on entry (the rho_j of
    (14) are the same-stage values of (10)) and the normalised one, ghosts included, on exit.
    """
    w0_unit = self_kernel_unit(kernel_id)
    for i in range(n_real):
        norm[i] = m[i] / rho[i] * (w0_unit / pair_smoothing_length(pair_h_id, h[i], h[i]))
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        w = pair_w[k]
        norm[i] += m[j] / rho[j] * w
        if j < n_real:
            norm[j] += m[i] / rho[i] * w
    for i in range(n_real):
        rho[i] /= norm[i]
    copy_to_ghosts(rho, ghost_src, n_real, n_total)


@njit(cache=True)
def continuity_rate(
    drho: FloatArray,
    m: FloatArray,
    v: FloatArray,
    n_real: int,
    pair_i: IntArray,
    pair_j: IntArray,
    pair_gw: FloatArray,
    n_pairs: int,
) -> None:
    """Continuity equation (13)/(20): drho_i/dt = sum_j m_j v_ij dW_ij/dx_i."""
    for i in range(n_real):
        drho[i] = 0.0
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        vg = (v[i] - v[j]) * pair_gw[k]
        drho[i] += m[j] * vg
        if j < n_real:
            drho[j] += m[i] * vg


# error_model="numpy": a division by zero gives inf/nan (caught by the CFL check as a
# non-physical state) instead of a branch per division, which lets this loop be vectorised.
@njit(cache=True, error_model="numpy")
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
) -> None:
    """Ideal-gas equation of state p = (gamma-1) rho e, c = sqrt(gamma p / rho).

    Gives the ghosts their sources' e first (``rho`` must be complete, ghosts included).  Also
    starts the per-particle signal speed of the CFL condition (26) at c, and stores p/rho^2, the
    per-particle factor of the pressure terms of (21)-(22).
    """
    for g in range(n_total - n_real):
        e[n_real + g] = e[ghost_src[g]]
    equation_of_state_in(rho, e, gamma, p, c, signal, p_over_rho2, 0, n_total)


@njit(cache=True, error_model="numpy")
def equation_of_state_in(
    rho: FloatArray,
    e: FloatArray,
    gamma: float,
    p: FloatArray,
    c: FloatArray,
    signal: FloatArray,
    p_over_rho2: FloatArray,
    first: int,
    last: int,
) -> None:
    """:func:`equation_of_state` for the particles ``first .. last-1`` (their e complete), on
    views from 0 (a loop from a variable start is not vectorised)."""
    rho, e, p, c = rho[first:last], e[first:last], p[first:last], c[first:last]
    signal, p_over_rho2 = signal[first:last], p_over_rho2[first:last]
    for k in range(last - first):
        pk = (gamma - 1.0) * rho[k] * e[k]
        ck = math.sqrt(gamma * max(pk, 0.0) / rho[k])  # c = 0 where p <= 0
        p[k] = pk
        c[k] = ck
        signal[k] = ck
        p_over_rho2[k] = pk / (rho[k] * rho[k])


@njit(cache=True, error_model="numpy")
def pressure_force(
    acc: FloatArray,
    dedt: FloatArray,
    m: FloatArray,
    v: FloatArray,
    p_over_rho2: FloatArray,
    own_share: float,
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
    """Pressure part of momentum (21) and of the energy equation, with sigma = -p (Euler system).

    Sets (not adds) ``acc`` and ``dedt`` of real particles and ``wall_force`` /
    ``wall_power``: this is the first rate term of every stage.
    dv_i/dt = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) dW_ij/dx_i,
    de_i/dt = sum_j m_j (s p_i/rho_i^2 + (1 - s) p_j/rho_j^2) v_ij dW_ij/dx_i with s =
    ``own_share`` (:mod:`fluid.energy`: 1/2 is the paper's (22), 1 the compatible form).
    Also sets each pair's energy coefficients ``pair_ea`` / ``pair_eb``
    (:mod:`fluid.conservative_step`).
    """
    for i in range(n_real):
        acc[i] = 0.0
        dedt[i] = 0.0
    wall_force[:] = 0.0
    wall_power[:] = 0.0
    other_share = 1.0 - own_share
    run = pair_i[0] if n_pairs > 0 else 0
    acc_run = 0.0
    dedt_run = 0.0
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        if i != run:
            acc[run] += acc_run
            dedt[run] += dedt_run
            run = i
            acc_run = 0.0
            dedt_run = 0.0
        gw = pair_gw[k]
        pi = p_over_rho2[i]
        pj = p_over_rho2[j]
        f = (pi + pj) * gw
        vij = v[i] - v[j]
        share_i = own_share * pi + other_share * pj
        coefficient_i = m[j] * share_i * gw
        pair_ea[k] = coefficient_i
        acc_run -= m[j] * f
        dedt_run += coefficient_i * vij
        if j < n_real:
            coefficient_j = m[i] * (pi + pj - share_i) * gw
            pair_eb[k] = coefficient_j
            acc[j] += m[i] * f
            dedt[j] += coefficient_j * vij
        else:
            pair_eb[k] = coefficient_i - m[j] * f  # the real side of the wall's work
            side = ghost_side[j - n_real]
            force = -m[i] * m[j] * f
            wall_force[side] += force
            wall_power[side] += force * v[i] + m[i] * coefficient_i * vij
    if n_pairs > 0:
        acc[run] += acc_run
        dedt[run] += dedt_run


@njit(cache=True, error_model="numpy")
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
) -> None:
    """:func:`pressure_force` and Monaghan's artificial viscosity (17)–(19) in one pass.

    The same terms as :func:`pressure_force` followed by
    :func:`fluid.effect_kernels.artificial_viscosity` (the solver uses this when the artificial
    viscosity is the first rate effect, so nothing is evaluated in between): Theta_ij is added
    to p_i/rho_i^2 + p_j/rho_j^2 of the approaching pairs, as (21)–(22) write it (each particle's
    energy gets Theta_ij/2 whatever ``own_share``), and the pair arrays are read once instead of
    twice.  Equal to the two kernels up to round-off.  Sets
    ``acc``, ``dedt``, ``wall_force``, ``wall_power``, ``pair_ea`` and ``pair_eb`` like
    :func:`pressure_force`.
    """
    for i in range(n_real):
        acc[i] = 0.0
        dedt[i] = 0.0
    wall_force[:] = 0.0
    wall_power[:] = 0.0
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
        0,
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


@njit(cache=True, error_model="numpy")
def pressure_and_viscosity_pairs(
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
    first: int,
    last: int,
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
    """The pair loop of :func:`pressure_and_artificial_viscosity` over pairs ``first ..
    last-1``, adding to ``acc``, ``dedt``, ``signal``, ``wall_force`` and ``wall_power``."""
    pair_i, pair_j, pair_dx, pair_gw = (
        pair_i[first:last],
        pair_j[first:last],
        pair_dx[first:last],
        pair_gw[first:last],
    )
    pair_ea, pair_eb = pair_ea[first:last], pair_eb[first:last]
    sound_factor = 1.0 + 0.6 * a
    other_share = 1.0 - own_share
    run = pair_i[0] if last > first else 0
    acc_run = 0.0
    dedt_run = 0.0
    signal_run = 0.0
    for k in range(last - first):
        i = pair_i[k]
        j = pair_j[k]
        if i != run:
            acc[run] += acc_run
            dedt[run] += dedt_run
            signal[run] = max(signal[run], signal_run)
            run = i
            acc_run = 0.0
            dedt_run = 0.0
            signal_run = 0.0
        vij = v[i] - v[j]
        dx = pair_dx[k]
        vx = vij * dx
        pi = p_over_rho2[i]
        pj = p_over_rho2[j]
        stress = pi + pj
        share_i = own_share * pi + other_share * pj
        if vx < 0.0:  # approaching: eqs. (17)-(18)
            hij = pair_smoothing_length(pair_h_id, h[i], h[j])
            eta = phi_factor * hij
            phi = hij * vx / (dx * dx + eta * eta)
            cbar = 0.5 * (c[i] + c[j])
            theta = (-a * cbar * phi + b * phi * phi) / (0.5 * (rho[i] + rho[j]))
            stress += theta
            share_i += 0.5 * theta
            signal_run = max(signal_run, c[i] * sound_factor - 0.6 * b * phi)
            if j < n_real:
                sig_j = c[j] * sound_factor - 0.6 * b * phi
                if sig_j > signal[j]:
                    signal[j] = sig_j
        gw = pair_gw[k]
        # the pair's scatter, written out as in pressure_force (change both together): a shared
        # compiled helper, inlined or not, made Sod at 3204 particles 4.7x slower (measured)
        f = stress * gw
        coefficient_i = m[j] * share_i * gw
        pair_ea[k] = coefficient_i
        acc_run -= m[j] * f
        dedt_run += coefficient_i * vij
        if j < n_real:
            coefficient_j = m[i] * (stress - share_i) * gw
            pair_eb[k] = coefficient_j
            acc[j] += m[i] * f
            dedt[j] += coefficient_j * vij
        else:
            pair_eb[k] = coefficient_i - m[j] * f  # the real side of the wall's work
            side = ghost_side[j - n_real]
            force = -m[i] * m[j] * f
            wall_force[side] += force
            wall_power[side] += force * v[i] + m[i] * coefficient_i * vij
    if last > first:
        acc[run] += acc_run
        dedt[run] += dedt_run
        signal[run] = max(signal[run], signal_run)
