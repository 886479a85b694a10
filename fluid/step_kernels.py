"""Compiled kernels of the time step: its limits (:func:`time_step`) and the Runge–Kutta stage
update (:func:`rk_stage`); array conventions in :mod:`fluid.core_kernels`."""

from __future__ import annotations

import math

from numba import njit

from .arrays import FloatArray

#: what :func:`time_step`'s limit code names
CFL_LIMIT, FORCE_LIMIT, ENERGY_LIMIT = 0, 1, 2


@njit(cache=True)
def largest(values: FloatArray, n: int) -> float:
    """max(values[:n]) (a compiled loop costs less than numpy's call overhead at this size)."""
    top = values[0]
    for k in range(1, n):
        top = max(top, values[k])
    return top


@njit(cache=True)
def smallest_ratio(h: FloatArray, signal: FloatArray, first: int, last: int) -> tuple[float, int]:
    """``(min_i h_i / signal_i, i)`` over the particles ``first .. last-1`` with signal_i > 0,
    the first such i on ties; ``(inf, -1)`` if none."""
    best = math.inf
    at = -1
    for i in range(first, last):
        if signal[i] > 0.0:
            dt_i = h[i] / signal[i]
            if dt_i < best:
                best = dt_i
                at = i
    return best, at


@njit(cache=True)
def smallest_energy_ratio(e: FloatArray, dedt: FloatArray, first: int, last: int) -> tuple[float, int]:
    """``(min_i e_i / -de_i/dt, i)`` over the particles ``first .. last-1`` whose e falls."""
    best = math.inf
    at = -1
    for i in range(first, last):
        if dedt[i] < 0.0:
            dt_i = e[i] / -dedt[i]
            if dt_i < best:
                best = dt_i
                at = i
    return best, at


@njit(cache=True)
def step_limits_in(
    h: FloatArray,
    signal: FloatArray,
    force_signal: FloatArray,
    force_limited: bool,
    e: FloatArray,
    dedt: FloatArray,
    first: int,
    last: int,
) -> tuple[float, int, float, int, float, int]:
    """The three ratios of :func:`time_step` over particles ``first .. last-1``:
    ``(cfl, i_cfl, force, i_force, energy, i_energy)`` (force ``(inf, -1)`` unless
    ``force_limited``)."""
    cfl, i_cfl = smallest_ratio(h, signal, first, last)
    force, i_force = math.inf, -1
    if force_limited:
        force, i_force = smallest_ratio(h, force_signal, first, last)
    energy, i_energy = smallest_energy_ratio(e, dedt, first, last)
    return cfl, i_cfl, force, i_force, energy, i_energy


@njit(cache=True)
def step_from_limits(
    cfl: float,
    i_cfl: int,
    force: float,
    i_force: int,
    energy: float,
    i_energy: int,
    courant: float,
    force_factor: float,
    energy_factor: float,
) -> tuple[float, int, int]:
    """:func:`time_step`'s result from the smallest ratios."""
    dt, at, limit = courant * cfl, i_cfl, CFL_LIMIT
    if force_factor * force < dt:
        dt, at, limit = force_factor * force, i_force, FORCE_LIMIT
    if energy_factor * energy < dt:
        return energy_factor * energy, i_energy, ENERGY_LIMIT
    return dt, at, limit


@njit(cache=True)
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
) -> tuple[float, int, int]:
    """Time step of the CFL condition (26), the force criterion and the energy-step criterion.

    dt = min(courant * min_i h_i / signal_i, force_factor * min_i h_i / force_signal_i,
    energy_factor * min_i e_i / (-de_i/dt)).  The signal speed of (26) is the sound speed raised
    by the dissipative terms (artificial viscosity, viscous stress, conduction); the force signal
    speed, set only when ``force_limited``, is raised by the forces that act on single particles
    (a body force, the wall repulsion: sqrt(h |a|) and contact limits), whose criterion is not an
    acoustic stability limit and keeps its own factor.  The energy criterion runs over the
    particles whose internal energy falls (de_i/dt < 0): a step may take at most the fraction
    ``energy_factor`` of a particle's e, so an explicit step cannot overshoot e below zero where
    (26) alone would allow it (the standard SPH energy criterion; it does not touch the total
    energy, unlike clipping e).  Returns ``(dt, i, limit)``: the particle whose limit is the
    smallest and which limit it is (:data:`CFL_LIMIT`, :data:`FORCE_LIMIT`, :data:`ENERGY_LIMIT`).
    """
    cfl, i_cfl, force, i_force, energy, i_energy = step_limits_in(
        h, signal, force_signal, force_limited, e, dedt, 0, n_real
    )
    return step_from_limits(cfl, i_cfl, force, i_force, energy, i_energy, courant, force_factor, energy_factor)


@njit(cache=True)
def cfl_step(h: FloatArray, signal: FloatArray, n_real: int, courant: float) -> float:
    """Time step by the CFL condition (26) alone: dt = courant * min_i h_i / signal_i."""
    dt, _ = smallest_ratio(h, signal, 0, n_real)
    return courant * dt


@njit(cache=True)
def nearest_to_wall(x: FloatArray, v: FloatArray, n_real: int, wall_x: float, side: int) -> tuple[int, float, float]:
    """``(i, gap, velocity)`` of the real particle nearest to wall ``side`` (0 = left): its
    distance into the gas (negative when beyond the wall) and its velocity towards the gas."""
    best = 0
    gap = math.inf
    for i in range(n_real):
        d = x[i] - wall_x if side == 0 else wall_x - x[i]
        if d < gap:
            gap = d
            best = i
    return best, gap, v[best] if side == 0 else -v[best]


@njit(cache=True)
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
) -> int:
    """One Shu–Osher stage in place on (x, v, e[, rho]); dx/dt = v is eq. (23).

    With ``save_start`` (the first stage, which starts from U(n)) the state is first copied to
    (x0, v0, e0[, rho0]) for the later stages, in the same pass.  The stage's wall force and
    power are added to the step's impulse and work with ``weight_dt`` = b_k dt.  With ``check``
    (the last stage) returns the first particle whose new state is not physical (x or v not
    finite, an integrated rho not > 0, and with ``check_energy`` e not > 0), else -1: caught
    here, before the next neighbour search sorts a NaN.  (The conservative energy step checks
    e itself, after its correction.)
    """
    for side in range(2):
        wall_impulse[side] += weight_dt * wall_force[side]
        wall_work[side] += weight_dt * wall_power[side]
    bad, bad_rho = rk_update(
        alpha,
        beta_dt,
        0,
        n,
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
    return bad if bad >= 0 else bad_rho


@njit(cache=True)
def rk_update(
    alpha: float,
    beta_dt: float,
    first: int,
    last: int,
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
    check: bool,
    check_energy: bool,
) -> tuple[int, int]:
    """The particle loop of :func:`rk_stage` over ``first .. last-1``: ``(bad, bad_rho)``, the
    first particle whose x, v (or e) and the first whose integrated rho is not physical (-1 if
    none).  On views from 0: a loop from a variable start is not vectorised."""
    x0, v0, e0, rho0 = x0[first:last], v0[first:last], e0[first:last], rho0[first:last]
    x, v, e, rho = x[first:last], v[first:last], e[first:last], rho[first:last]
    acc, dedt, drho = acc[first:last], dedt[first:last], drho[first:last]
    keep = 1.0 - alpha
    bad = -1
    for i in range(last - first):
        if save_start:
            x0[i] = x[i]
            v0[i] = v[i]
            e0[i] = e[i]
        x[i] = alpha * x0[i] + keep * x[i] + beta_dt * v[i]
        v[i] = alpha * v0[i] + keep * v[i] + beta_dt * acc[i]
        e[i] = alpha * e0[i] + keep * e[i] + beta_dt * dedt[i]
        if (
            check
            and bad < 0
            and not (
                math.isfinite(x[i]) and math.isfinite(v[i]) and (not check_energy or (e[i] > 0.0 and e[i] < math.inf))
            )
        ):
            bad = first + i
    bad_rho = -1
    if integrate_rho:
        for i in range(last - first):
            if save_start:
                rho0[i] = rho[i]
            rho[i] = alpha * rho0[i] + keep * rho[i] + beta_dt * drho[i]
            if check and bad_rho < 0 and not (rho[i] > 0.0 and rho[i] < math.inf):
                bad_rho = first + i
    return bad, bad_rho
