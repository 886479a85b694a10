"""Explicit strong-stability-preserving Runge–Kutta integrators (registry :data:`INTEGRATORS`).

Written in Shu–Osher form so that a stage needs only the start-of-step state and the previous
stage: U(k) = alpha_k U(n) + (1 - alpha_k) U(k-1) + beta_k dt L(U(k-1)), with L(U(k-1))
evaluated at t + c_(k-1) dt.  ``weights`` are the equivalent Butcher weights b, used to integrate
the stage values of wall power and impulse over a step with the same accuracy as the state; the
compiled stage update is :func:`fluid.step_kernels.rk_stage`.
"""

from __future__ import annotations

from typing import Any

from .params import Param
from .relocated import forward


def __getattr__(name: str) -> Any:
    """The compiled stage update, ``rk_stage``, lives in :mod:`fluid.step_kernels`."""
    return forward(__name__, "step_kernels", name)


class Integrator:
    """Base of the integrator registry entries."""

    PARAMS: tuple[Param, ...] = ()
    ALPHA: tuple[float, ...] = ()
    BETA: tuple[float, ...] = ()
    STAGE_TIMES: tuple[float, ...] = ()
    WEIGHTS: tuple[float, ...] = ()

    def __init__(self, params: dict[str, Any]) -> None:
        self.params = params

    @property
    def stages(self) -> tuple[tuple[float, float, float, float], ...]:
        """``(alpha, beta, c, b)`` per stage."""
        return tuple(zip(self.ALPHA, self.BETA, self.STAGE_TIMES, self.WEIGHTS))


class SSPRK2(Integrator):
    """Heun's method, the optimal two-stage SSP RK2 (Shu & Osher 1988), second order."""

    ALPHA = (1.0, 0.5)
    BETA = (1.0, 0.5)
    STAGE_TIMES = (0.0, 1.0)
    WEIGHTS = (0.5, 0.5)


class SSPRK3(Integrator):
    """Shu–Osher three-stage SSP RK3, third order."""

    ALPHA = (1.0, 0.75, 1.0 / 3.0)
    BETA = (1.0, 0.25, 2.0 / 3.0)
    STAGE_TIMES = (0.0, 1.0, 0.5)
    WEIGHTS = (1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0)


INTEGRATORS = {"ssp_rk2": SSPRK2, "ssp_rk3": SSPRK3}
