"""Structural predictors: the wall motion given to the fluid before the structure has moved.

Piperno & Farhat (2001) show that the order of the structural predictor sets the order of the
interface energy error of a staggered scheme: O(H) without prediction, O(H^2) with a second-order
predictor. Ours are Taylor polynomials in tau = t - t_n built from the structure's outputs at t_n
(displacement q, velocity v, acceleration a; the rate of change of a from the last two steps),
one order higher for the displacement than for the velocity so both have the same local error.
Each is ``predict(system, tau) -> (q, v)`` in structure coordinates.
"""

from __future__ import annotations

from ..coupled import CoupledSystem


def predict_none(system: CoupledSystem, tau: float) -> tuple[float, float]:
    """Hold: q(t_n + tau) = q_n, v = v_n (the conventional serial staggered procedure, CSS)."""
    return system.q, system.v


def predict_first_order(system: CoupledSystem, tau: float) -> tuple[float, float]:
    """q = q_n + tau v_n, v = v_n + tau a_n: local error O(tau^2)."""
    return system.q + tau * system.v, system.v + tau * system.a


def predict_second_order(system: CoupledSystem, tau: float) -> tuple[float, float]:
    """q = q_n + tau v_n + tau^2 a_n / 2, v = v_n + tau a_n + tau^2 j_n / 2, j_n = (a_n - a_{n-1}) / H_{n-1}."""
    a = system.a
    jerk = (a - system.a_prev) / system.H_prev
    return (system.q + tau * (system.v + 0.5 * tau * a), system.v + tau * (a + 0.5 * tau * jerk))


#: predictor name -> predict(system, tau)
PREDICTORS = {
    "none": predict_none,
    "first_order": predict_first_order,
    "second_order": predict_second_order,
}
