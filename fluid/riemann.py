"""Exact Riemann solver for the one-dimensional Euler equations of an ideal gas.

The reference solution against which the SPH gas solver is verified. It follows Toro,
*Riemann Solvers and Numerical Methods for Fluid Dynamics*, 3rd ed. (2009), chapter 4; equation
numbers below are that edition's. The seed paper (Frunzulica et al. 2010) states no Riemann
equations: it only shows the Riemann problem of its shock tube (its Fig. 7).

Contents: the star region by Newton iteration on Toro's pressure function (4.5)-(4.9), vacuum
generation (Sec. 4.6), a vectorised sampler of the self-similar solution (Sec. 4.5), wave speeds
and arrival times, and the shock driven by a rigid piston, hence the shock reflected from a rigid
wall (the wall is a piston at rest).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .arrays import FloatArray

_RELATIVE_TOLERANCE = 1e-14  # quadratic convergence: the error after this change is round-off
_MAX_NEWTON_ITERATIONS = 100
_EPSILON = float(np.finfo(float).eps)
_PVRS_PRESSURE_RATIO = 2.0  # Toro's Quser: below this ratio the linearised guess is trusted


def _require(name: str, value: object, allowed: str, ok: bool) -> None:
    if not ok:
        raise ValueError(f"{name} = {value!r} is not allowed: {allowed}")


def _check_gamma(gamma: float) -> float:
    _require(
        "gamma",
        gamma,
        "the ratio of specific heats must be a finite number > 1",
        isinstance(gamma, (int, float)) and math.isfinite(gamma) and gamma > 1.0,
    )
    return float(gamma)


@dataclass(frozen=True)
class GasState:
    """A uniform primitive state: density ``rho`` [kg/m3], velocity ``u`` [m/s], pressure ``p`` [Pa]."""

    rho: float
    u: float
    p: float

    def __post_init__(self) -> None:
        for name, allowed, positive in (
            ("rho", "the density must be a finite number > 0", True),
            ("u", "the velocity must be a finite number", False),
            ("p", "the pressure must be a finite number > 0", True),
        ):
            value = getattr(self, name)
            ok = isinstance(value, (int, float, np.floating, np.integer)) and math.isfinite(value)
            _require(name, value, allowed, ok and (value > 0 or not positive))
            object.__setattr__(self, name, float(value))

    def sound_speed(self, gamma: float) -> float:
        """Ideal-gas sound speed a = sqrt(gamma p / rho)."""
        return math.sqrt(gamma * self.p / self.rho)

    def mirrored(self) -> "GasState":
        """The same gas seen in the mirror x -> -x (velocity reversed)."""
        return GasState(self.rho, -self.u, self.p)


#: a state as given: a GasState or its (rho, u, p)
StateLike = GasState | Sequence[float]


def _as_state(value: StateLike, name: str) -> GasState:
    if isinstance(value, GasState):
        return value
    try:
        rho, u, p = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not allowed: give a GasState or (rho, u, p)") from None
    try:
        return GasState(rho, u, p)
    except ValueError as error:
        raise ValueError(f"{name}.{error}") from None


class FlowFields(NamedTuple):
    """Sampled fields: density, velocity, pressure and specific internal energy e = p/((gamma-1) rho)."""

    rho: FloatArray
    u: FloatArray
    p: FloatArray
    e: FloatArray


@dataclass(frozen=True)
class Wave:
    """A left or right nonlinear wave: ``kind`` is "shock" or "rarefaction".

    ``head_speed`` is the speed of its edge facing the undisturbed gas, ``tail_speed`` that of the
    edge facing the star region (Toro (4.55) and its right-side twin); for a shock both are the
    shock speed (4.52).
    """

    kind: str
    head_speed: float
    tail_speed: float


def _pressure_function(p: float, state: GasState, gamma: float) -> tuple[float, float]:
    """Toro's f_K(p) and its derivative: shock branch (4.6)-(4.8), rarefaction branch, f'_K (4.37)."""
    a = state.sound_speed(gamma)
    if p > state.p:
        coefficient_a = 2.0 / ((gamma + 1.0) * state.rho)
        coefficient_b = (gamma - 1.0) / (gamma + 1.0) * state.p
        root = math.sqrt(coefficient_a / (p + coefficient_b))
        return (p - state.p) * root, root * (1.0 - 0.5 * (p - state.p) / (p + coefficient_b))
    ratio = p / state.p
    value = 2.0 * a / (gamma - 1.0) * (ratio ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)
    if ratio == 0.0:  # the vacuum front: f_K is finite, its slope infinite
        return value, math.inf
    # ratio**z / ratio, not ratio**(z - 1): near vacuum a float division overflows to inf, a power raises
    return value, ratio ** ((gamma - 1.0) / (2.0 * gamma)) / ratio / (state.rho * a)


def _initial_guess(left: GasState, right: GasState, gamma: float) -> float:
    """Toro's adaptive guess (Sec. 4.3.2): PVRS (4.47), two-rarefaction (4.46) or two-shock (4.48)."""
    a_left, a_right = left.sound_speed(gamma), right.sound_speed(gamma)
    p_min, p_max = min(left.p, right.p), max(left.p, right.p)
    p_pv = max(0.0, 0.5 * (left.p + right.p) - 0.125 * (right.u - left.u) * (left.rho + right.rho) * (a_left + a_right))
    if p_max / p_min <= _PVRS_PRESSURE_RATIO and p_min <= p_pv <= p_max:
        return p_pv
    if p_pv < p_min:
        z = (gamma - 1.0) / (2.0 * gamma)
        numerator = a_left + a_right - 0.5 * (gamma - 1.0) * (right.u - left.u)
        return (numerator / (a_left / left.p**z + a_right / right.p**z)) ** (1.0 / z)
    weights = [
        math.sqrt(2.0 / ((gamma + 1.0) * s.rho) / ((gamma - 1.0) / (gamma + 1.0) * s.p + p_pv)) for s in (left, right)
    ]
    guess = (weights[0] * left.p + weights[1] * right.p - (right.u - left.u)) / sum(weights)
    return guess if guess > 0.0 else p_min  # a non-positive two-shock guess is only a start point


def _star_pressure(left: GasState, right: GasState, gamma: float) -> tuple[float, int]:
    """Root of f(p) = f_L + f_R + (u_R - u_L) (4.5) by Newton's method (4.44).

    f is increasing and concave (Sec. 4.3.1), so after at most one overshoot below the root the
    iterates rise monotonically to it; an overshoot to p <= 0 is pulled back to a fraction of the
    previous iterate. It stops when the relative change is 1e-14 or the residual is at the
    round-off level of its terms, which near vacuum is coarser than that (returns p*, iterations).
    """
    p = _initial_guess(left, right, gamma)
    for iteration in range(1, _MAX_NEWTON_ITERATIONS + 1):
        f_left, df_left = _pressure_function(p, left, gamma)
        f_right, df_right = _pressure_function(p, right, gamma)
        residual = f_left + f_right + right.u - left.u
        # Near vacuum f is a small difference of large terms: stop at that round-off floor.
        noise_floor = 4.0 * _EPSILON * (abs(f_left) + abs(f_right) + abs(right.u) + abs(left.u))
        if abs(residual) <= noise_floor:
            return p, iteration
        p_next = p - residual / (df_left + df_right)
        if p_next <= 0.0:
            p_next = 1e-3 * p
        if abs(p_next - p) <= _RELATIVE_TOLERANCE * 0.5 * (p_next + p):
            return p_next, iteration
        p = p_next
    raise RuntimeError(
        f"Newton iteration for p* did not converge in {_MAX_NEWTON_ITERATIONS} steps "
        f"(left={left}, right={right}, gamma={gamma}, last p={p})"
    )


def _left_side(state: GasState, p_star: float, gamma: float) -> tuple[float, float, Wave]:
    """Star density, the side's star velocity u_L - f_L(p*) and the left wave (Sec. 4.4.1).

    Right-side quantities come from this function applied to the mirrored problem.
    """
    a = state.sound_speed(gamma)
    u_star_side = state.u - _pressure_function(p_star, state, gamma)[0]
    ratio = p_star / state.p
    if p_star > state.p:
        g = (gamma - 1.0) / (gamma + 1.0)
        rho_star = state.rho * (ratio + g) / (g * ratio + 1.0)  # (4.50)
        speed = state.u - a * math.sqrt((gamma + 1.0) / (2.0 * gamma) * ratio + (gamma - 1.0) / (2.0 * gamma))  # (4.52)
        return rho_star, u_star_side, Wave("shock", speed, speed)
    rho_star = state.rho * ratio ** (1.0 / gamma)  # (4.53)
    a_star = a * ratio ** ((gamma - 1.0) / (2.0 * gamma))  # (4.54)
    return rho_star, u_star_side, Wave("rarefaction", state.u - a, u_star_side - a_star)  # (4.55)


def _mirror(wave: Wave) -> Wave:
    return Wave(wave.kind, -wave.head_speed, -wave.tail_speed)


def _sample_left_side(
    s: FloatArray, state: GasState, wave: Wave, rho_star: float, p_star: float, u_star_side: float, gamma: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Left half of the self-similar solution W(s = x/t) (Toro Sec. 4.5, Fig. 4.14, fan (4.56))."""
    undisturbed = s < wave.head_speed
    rho = np.where(undisturbed, state.rho, rho_star)
    u = np.where(undisturbed, state.u, u_star_side)
    p = np.where(undisturbed, state.p, p_star)
    if wave.kind == "rarefaction":
        in_fan = ~undisturbed & (s <= wave.tail_speed)
        s_fan = s[in_fan]  # the powers are costly: evaluate them only inside the fan
        a = state.sound_speed(gamma)
        base = 2.0 / (gamma + 1.0) + (gamma - 1.0) / ((gamma + 1.0) * a) * (state.u - s_fan)
        rho[in_fan] = state.rho * base ** (2.0 / (gamma - 1.0))
        u[in_fan] = 2.0 / (gamma + 1.0) * (a + 0.5 * (gamma - 1.0) * state.u + s_fan)
        p[in_fan] = state.p * base ** (2.0 * gamma / (gamma - 1.0))
    return rho, u, p


@dataclass(frozen=True)
class RiemannSolution:
    """The exact solution of one Riemann problem; build it with :func:`solve_riemann`.

    In a vacuum solution (``vacuum`` true) ``p_star`` and both star densities are 0, ``u_star`` is
    NaN and the two rarefaction tails are the vacuum fronts u_L + 2a_L/(gamma-1), u_R - 2a_R/(gamma-1).
    """

    left: GasState
    right: GasState
    gamma: float
    p_star: float
    u_star: float
    rho_star_left: float
    rho_star_right: float
    left_wave: Wave
    right_wave: Wave
    vacuum: bool
    iterations: int

    def wave_speeds(self) -> dict[str, float]:
        """Speeds of left head/tail, contact and right tail/head, ordered from left to right."""
        return {
            "left_head": self.left_wave.head_speed,
            "left_tail": self.left_wave.tail_speed,
            "contact": self.u_star,
            "right_tail": self.right_wave.tail_speed,
            "right_head": self.right_wave.head_speed,
        }

    def wave_positions(self, t: float, x0: float = 0.0) -> dict[str, float]:
        """Positions at time ``t`` of the waves of :meth:`wave_speeds`, started from ``x0``."""
        return {name: x0 + speed * t for name, speed in self.wave_speeds().items()}

    def arrival_time(self, x: float, x0: float = 0.0) -> float:
        """Time at which the first wave started at ``x0`` reaches position ``x``.

        Parameters
        ----------
        x, x0 : float
            The position watched (a boundary) and the initial discontinuity [m].

        Returns
        -------
        float
            The arrival time [s]; 0 at ``x0``; ``inf`` if every wave moves away from ``x``. With
            rigid walls at x_left < x0 < x_right and the gas at rest next to them, the exact
            solution holds in the tube until ``min(arrival_time(x_left), arrival_time(x_right))``.
        """
        if x == x0:
            return 0.0
        speed = self.left_wave.head_speed if x < x0 else self.right_wave.head_speed
        return (x - x0) / speed if (x - x0) * speed > 0.0 else math.inf

    def sample(self, x: npt.ArrayLike, t: float, x0: float = 0.0) -> FlowFields:
        """Exact fields of the self-similar solution W((x - x0) / t) (Toro Sec. 4.5), vectorised.

        Parameters
        ----------
        x : array_like
            Positions [m], any shape.
        t : float
            Time since the membrane burst [s], >= 0; at t = 0 the initial data (left for x < x0).
        x0 : float
            Position of the initial discontinuity [m].

        Returns
        -------
        FlowFields
            Arrays rho, u, p, e of the shape of ``x``. In a vacuum region rho = p = 0 and u, e are NaN.
        """
        _require("t", t, "the time must be a finite number >= 0", math.isfinite(t) and t >= 0.0)
        x = np.asarray(x, dtype=float)
        if t == 0.0:
            s = np.where(x < x0, -np.inf, np.inf)
        else:
            s = (x - x0) / t
        # In vacuum each side's star velocity is its vacuum front (its rarefaction tail, a* = 0).
        left_u_star = self.left_wave.tail_speed if self.vacuum else self.u_star
        right_u_star = self.right_wave.tail_speed if self.vacuum else self.u_star
        left = _sample_left_side(s, self.left, self.left_wave, self.rho_star_left, self.p_star, left_u_star, self.gamma)
        right = _sample_left_side(
            -s,
            self.right.mirrored(),
            _mirror(self.right_wave),
            self.rho_star_right,
            self.p_star,
            -right_u_star,
            self.gamma,
        )
        split = 0.5 * (left_u_star + right_u_star)
        on_left = s <= split
        rho = np.where(on_left, left[0], right[0])
        u = np.where(on_left, left[1], -right[1])
        p = np.where(on_left, left[2], right[2])
        if self.vacuum:
            u = np.where((s > left_u_star) & (s < right_u_star), np.nan, u)
        with np.errstate(invalid="ignore", divide="ignore"):
            e = np.where(rho > 0.0, p / ((self.gamma - 1.0) * rho), np.nan)
        return FlowFields(rho, u, p, e)


def solve_riemann(left: StateLike, right: StateLike, gamma: float = 1.4) -> RiemannSolution:
    """Solve the Riemann problem of the ideal-gas Euler equations exactly (Toro ch. 4).

    Parameters
    ----------
    left, right : GasState or (rho, u, p)
        The uniform states left and right of the initial discontinuity.
    gamma : float
        Ratio of specific heats, > 1, the same on both sides.

    Returns
    -------
    RiemannSolution
        Star state (p* from (4.5), u* from (4.9), densities (4.50)/(4.53)), both waves, and the
        sampler. When the pressure positivity condition (4.40), 2(a_L + a_R)/(gamma - 1) > u_R - u_L,
        fails, vacuum is generated and the vacuum solution (Toro Sec. 4.6) is returned.

    Raises
    ------
    ValueError
        Naming the parameter and value: rho or p not finite and > 0, u not finite, gamma <= 1.
    """
    gamma = _check_gamma(gamma)
    left, right = _as_state(left, "left"), _as_state(right, "right")
    a_left, a_right = left.sound_speed(gamma), right.sound_speed(gamma)
    vacuum = 2.0 * (a_left + a_right) / (gamma - 1.0) <= right.u - left.u
    p_star, iterations = (0.0, 0) if vacuum else _star_pressure(left, right, gamma)
    if p_star < sys.float_info.min:  # so near the positivity limit that p* underflows: vacuum
        vacuum, p_star = True, 0.0
    rho_left, u_left, left_wave = _left_side(left, p_star, gamma)
    rho_right, minus_u_right, right_wave = _left_side(right.mirrored(), p_star, gamma)
    u_star = math.nan if vacuum else 0.5 * (u_left - minus_u_right)  # (4.9)
    return RiemannSolution(
        left, right, gamma, p_star, u_star, rho_left, rho_right, left_wave, _mirror(right_wave), vacuum, iterations
    )


@dataclass(frozen=True)
class ShockSolution:
    """A single shock of speed ``speed`` with gas ``ahead`` of it and gas ``behind`` it."""

    speed: float
    ahead: GasState
    behind: GasState


def piston_shock(gas: StateLike, piston_velocity: float, gamma: float = 1.4, gas_side: str = "right") -> ShockSolution:
    """Shock driven by a rigid piston moving at constant velocity into a uniform gas.

    Behind the shock the gas moves with the piston; its pressure solves f_K(p) = w (Toro (4.6)),
    w the speed of the piston relative to the gas, which on the shock branch is the quadratic
    (p - p_K)^2 = w^2 (p + B_K) / A_K (A_K, B_K of (4.8)), solved in closed form. Density (4.50),
    speed (4.52) or its right-side twin.

    Parameters
    ----------
    gas : GasState or (rho, u, p)
        The undisturbed gas next to the piston.
    piston_velocity : float
        Piston velocity [m/s] along +x; it must move into the gas at least as fast as the gas.
    gamma : float
        Ratio of specific heats, > 1.
    gas_side : {"right", "left"}
        The side of the piston on which the gas lies.

    Returns
    -------
    ShockSolution
        ``ahead`` = ``gas``; ``behind`` moves at ``piston_velocity``.

    Raises
    ------
    ValueError
        For a withdrawing piston (it makes a rarefaction: use :func:`solve_riemann` with the gas
        and its mirror image about the piston), or bad ``gas``, ``gamma``, ``gas_side``.
    """
    gamma = _check_gamma(gamma)
    gas = _as_state(gas, "gas")
    _require("gas_side", gas_side, 'use "left" or "right"', gas_side in ("left", "right"))
    _require(
        "piston_velocity",
        piston_velocity,
        "must be a finite number",
        isinstance(piston_velocity, (int, float)) and math.isfinite(piston_velocity),
    )
    seen_from_right = gas if gas_side == "right" else gas.mirrored()  # piston on the left
    approach = (piston_velocity if gas_side == "right" else -piston_velocity) - seen_from_right.u
    _require(
        "piston_velocity",
        piston_velocity,
        f"the piston must move into the gas (velocity towards the gas >= gas velocity "
        f"{gas.u!r}); a withdrawing piston makes a rarefaction: use solve_riemann with the "
        f"mirrored state",
        approach >= 0.0,
    )
    k = approach**2 * (gamma + 1.0) * gas.rho / 2.0  # w^2 / A_K
    offset = gas.p + (gamma - 1.0) / (gamma + 1.0) * gas.p  # p_K + B_K
    p_behind = gas.p + 0.5 * (k + math.sqrt(k * k + 4.0 * k * offset))
    rho_behind, _, wave = _left_side(seen_from_right.mirrored(), p_behind, gamma)
    speed = -wave.head_speed if gas_side == "right" else wave.head_speed
    return ShockSolution(speed, gas, GasState(rho_behind, float(piston_velocity), p_behind))


def reflected_shock(
    pre_shock: StateLike, post_shock: StateLike, gamma: float = 1.4, rtol: float = 1e-6
) -> ShockSolution:
    """Shock reflected from a rigid fixed wall when an incident shock arrives there.

    The reflected shock runs back into the post-shock gas and brings it to rest: it is
    :func:`piston_shock` with the wall as a piston at rest.

    Parameters
    ----------
    pre_shock : GasState or (rho, u, p)
        Gas between the incident shock and the wall; it touches the wall, so it is at rest.
    post_shock : GasState or (rho, u, p)
        Gas behind the incident shock, flowing towards the wall (the wall lies where u points).
    gamma : float
        Ratio of specific heats, > 1.
    rtol : float
        Largest relative mismatch of the momentum and energy Rankine-Hugoniot conditions allowed
        between the two states (states rounded to 6 digits pass).

    Returns
    -------
    ShockSolution
        ``ahead`` = ``post_shock``, ``behind`` = the gas at the wall (u = 0), ``speed`` in the
        wall frame.

    Raises
    ------
    ValueError
        If ``pre_shock`` moves, if the states are not joined by a compressive shock, or bad input.
    """
    gamma = _check_gamma(gamma)
    pre, post = _as_state(pre_shock, "pre_shock"), _as_state(post_shock, "post_shock")
    scale = post.sound_speed(gamma) + abs(post.u)
    _require(
        "pre_shock.u",
        pre.u,
        "the gas between the incident shock and a fixed wall is at rest (u = 0)",
        abs(pre.u) <= 1e-12 * scale,
    )
    _require(
        "post_shock.p",
        post.p,
        f"an incident shock compresses the gas: need p > pre_shock.p = {pre.p!r}",
        post.p > pre.p,
    )
    _require(
        "post_shock.rho",
        post.rho,
        f"an incident shock compresses the gas: need rho > pre_shock.rho = {pre.rho!r}",
        post.rho > pre.rho,
    )
    incident_speed = post.rho * post.u / (post.rho - pre.rho)  # mass conservation across the shock
    mismatch = 0.0
    for flux in (
        lambda s, w: s.rho * w * w + s.p,  # momentum and enthalpy fluxes, shock frame
        lambda s, w: gamma * s.p / ((gamma - 1.0) * s.rho) + 0.5 * w * w,
    ):
        ahead, behind = flux(pre, -incident_speed), flux(post, post.u - incident_speed)
        mismatch = max(mismatch, abs(behind - ahead) / abs(ahead))
    _require(
        "post_shock",
        post,
        f"it is not joined to pre_shock by a shock: relative Rankine-Hugoniot mismatch {mismatch:.3g} > rtol = {rtol}",
        mismatch <= rtol,
    )
    return piston_shock(post, 0.0, gamma, gas_side="left" if post.u > 0.0 else "right")
