"""Relaxation accelerators: plain fixed point, constant under-relaxation, Aitken's dynamic relaxation.

All three update ``x_{k+1} = x_k + omega_k r_k`` with ``r_k = x~_k - x_k``; they differ in
``omega_k``. For a linear map ``x -> A x + b`` the iteration matrix is ``(1 - omega) I + omega A``,
whose eigenvalues are ``1 + omega (lambda_i - 1)``: a fixed ``omega`` can stabilise a divergent plain
iteration (spectral radius of ``A`` > 1, the added-mass instability) only when every eigenvalue of
``A`` lies on the same side of 1 (``Re lambda_i < 1`` for ``omega > 0``), and it must be small
enough for the eigenvalue farthest from 1. A relaxation never converges faster than the worst
eigenvalue allows; IQN-ILS (:mod:`.iqn_ils`) removes that limit.
"""

from __future__ import annotations

import math
from typing import Any

from ..spec import Scalar
from .base import SCALING, Acceleration
from .layout import InterfaceLayout


class PlainFixedPoint(Acceleration):
    """Gauss–Seidel fixed-point iteration without acceleration: ``x_{k+1} = x~_k``.

    Converges linearly with rate the spectral radius of ``H``'s Jacobian; diverges when it exceeds
    one (a light structure against a heavy fluid).
    """

    name = "none"
    summary = "plain fixed-point iteration x_{k+1} = H(x_k) (no acceleration)"
    options = {}

    def _update(self, x, x_tilde, r):
        return x_tilde.copy()

    def diagnostics(self) -> dict:
        return {"relaxation": 1.0}


class ConstantRelaxation(Acceleration):
    """Constant under-relaxation ``x_{k+1} = x_k + omega r_k`` with ``0 < omega <= 1``.

    Same update as Kratos's ``constant_relaxation`` (its ``alpha``) and preCICE's ``constant``.
    """

    name = "constant"
    summary = "constant under-relaxation x_{k+1} = x_k + omega (H(x_k) - x_k)"
    options = {
        "omega": Scalar(float, 0.5, "relaxation factor", low=0.0, low_open=True, high=1.0),
    }

    def _update(self, x, x_tilde, r):
        return x + self.omega * r

    def diagnostics(self) -> dict:
        return {"relaxation": self.omega}


#: first-iteration rules of Aitken's relaxation: name -> description (the docs list them)
AITKEN_FIRST_ITERATION = {
    "initial": "omega_1 = initial_relaxation in every step",
    "previous_limited": "omega_1 = sign(omega_prev) min(initial_relaxation, |omega_prev|), omega_prev the last "
    "factor of the previous step (preCICE's rule)",
    "kratos": "omega_1 = min(omega_prev, first_iteration_max), and the second iteration's recurrence continues "
    "from omega_prev, not from the omega_1 applied (KratosCoSimulation 10.4 aitken.py)",
}


class Aitken(Acceleration):
    """Aitken's dynamic relaxation (Irons & Tuck 1969; Küttler & Wall 2008, eq. for omega_i).

    From the second update of a step on, the factor is the secant estimate

    ``omega_k = -omega_{k-1} <r_{k-1}, r_k - r_{k-1}>_S / ||r_k - r_{k-1}||_S^2``,

    clipped to ``[relaxation_min, relaxation_max]`` (either may be ``None``: no bound), with the
    per-quantity weighted inner product of :mod:`.scaling`. On a one-dimensional linear map it is
    the secant method: the second update lands on the fixed point. The first update of a step
    uses the rule ``first_iteration`` (:data:`AITKEN_FIRST_ITERATION`). When ``r_k = r_{k-1}``
    exactly the estimate is undefined (Kratos returns NaN); the previous factor is kept. The last
    factor of a step is carried to the next whether the step converged or not, as both peers do.
    On a Jacobi (parallel) interface map, whose eigenvalues come in pairs ``±i sqrt(g)``, a single
    factor converges slowly at best: use IQN-ILS there.

    Unlike the seed paper's staggered algorithm (its Fig. 4, coupling eq. (28) to the gas) this
    iterates within the step; it is one of the accelerations of the implicit strategy.
    """

    name = "aitken"
    summary = "Aitken dynamic relaxation (Irons & Tuck; Kuettler & Wall 2008)"
    options = {
        "initial_relaxation": Scalar(
            float, 0.1, "relaxation factor of the first update (see first_iteration)", low=0.0, low_open=True, high=1.0
        ),
        "first_iteration": Scalar(
            str,
            "previous_limited",
            "rule for the first update of each step: "
            + "; ".join(f"{k}: {v}" for k, v in AITKEN_FIRST_ITERATION.items()),
            choices=tuple(AITKEN_FIRST_ITERATION),
        ),
        "first_iteration_max": Scalar(
            float, 0.45, "cap of the first update's factor with first_iteration: kratos", low=0.0, low_open=True
        ),
        "relaxation_min": Scalar(float, -2.0, "lower bound of the dynamic factor (null: none)", nullable=True),
        "relaxation_max": Scalar(
            float, 2.0, "upper bound of the dynamic factor (null: none)", low=0.0, low_open=True, nullable=True
        ),
        "scaling": SCALING,
    }

    def __init__(self, layout: InterfaceLayout | None = None, **options: Any) -> None:
        super().__init__(layout, **options)
        self._omega_carried = self.initial_relaxation  # last factor of the previous step
        self._omega_recurrence = self.initial_relaxation
        self._r_previous = None
        self.last_relaxation = math.nan

    def _check_relations(self):
        lo, hi = self.relaxation_min, self.relaxation_max
        if lo is not None and hi is not None and not lo < hi:
            return [f"relaxation_min = {lo!r} must be < relaxation_max = {hi!r}"]
        return []

    def _begin_step(self) -> None:
        self._r_previous = None

    def _update(self, x, x_tilde, r):
        if self._r_previous is None:
            omega = self._first_omega()
        else:
            w = self.weights
            dr = w * (r - self._r_previous)
            denominator = float(dr @ dr)
            omega = self._omega_recurrence
            if denominator > 0.0:
                omega = -self._omega_recurrence * float((w * self._r_previous) @ dr) / denominator
            if self.relaxation_max is not None and omega > self.relaxation_max:
                omega = self.relaxation_max
            elif self.relaxation_min is not None and omega < self.relaxation_min:
                omega = self.relaxation_min
            self._omega_recurrence = omega
        self._r_previous = r
        self.last_relaxation = omega
        return x + omega * r

    def _first_omega(self) -> float:
        carried = self._omega_carried
        if self.first_iteration == "initial":
            omega = self.initial_relaxation
            self._omega_recurrence = omega
        elif self.first_iteration == "previous_limited":
            omega = math.copysign(min(self.initial_relaxation, abs(carried)), carried)
            self._omega_recurrence = omega
        else:  # kratos: the recurrence is not told about the cap
            omega = min(carried, self.first_iteration_max)
            self._omega_recurrence = carried
        return omega

    def _end_step(self, converged, x, x_tilde) -> None:
        self._omega_carried = self._omega_recurrence
        self._r_previous = None

    def diagnostics(self) -> dict:
        return {"relaxation": self.last_relaxation}
