"""Interface convergence per quantity, and a fixed-point driver that follows the step protocol.

A step has converged when, for *every* quantity ``q`` of the layout,

``||r_q|| <= atol_q + rtol_q ||x~_q||``  with ``r = x~ - x``,

Euclidean norms over the quantity's components. Per-quantity tolerances keep a force of 1e3 N from
hiding a displacement error of 1e-6 m (and vice versa); ``atol`` is in the quantity's units,
``rtol`` is dimensionless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Iterator, Mapping

import numpy as np
from numpy.typing import ArrayLike

from .layout import AccelerationInputError, InterfaceLayout

if TYPE_CHECKING:
    from .base import Acceleration


@dataclass(frozen=True)
class Tolerance:
    """``atol`` (in the quantity's units) and ``rtol`` (relative to ``||x~_q||``); not both zero."""

    atol: float = 0.0
    rtol: float = 1e-6

    def __post_init__(self) -> None:
        for key in ("atol", "rtol"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise AccelerationInputError(f"tolerance {key} = {value!r}; allowed: a finite number >= 0")
        if self.atol == 0 and self.rtol == 0:
            raise AccelerationInputError(
                "tolerance atol = 0 and rtol = 0 can never be met; allowed: atol > 0 or rtol > 0"
            )


@dataclass(frozen=True)
class ConvergenceCheck:
    """Outcome of one check: the verdict and, per quantity, ``||r_q||`` and its limit."""

    converged: bool
    residual_norms: dict
    limits: dict

    def __iter__(self) -> Iterator[object]:  # ``converged, norms = criterion.check(x, x_tilde)``
        return iter((self.converged, self.residual_norms))


class ConvergenceCriterion:
    """Relative and absolute tolerances per quantity.

    Parameters
    ----------
    layout : InterfaceLayout
    tolerances : dict or Tolerance
        ``{quantity name: Tolerance or {"atol": .., "rtol": ..}}``; quantities left out get
        ``default``. A bare :class:`Tolerance` applies to every quantity.
    default : Tolerance
    """

    def __init__(
        self,
        layout: InterfaceLayout,
        tolerances: Tolerance | Mapping[str, Tolerance] | None = None,
        default: Tolerance = Tolerance(),
    ) -> None:
        if not isinstance(layout, InterfaceLayout):
            raise AccelerationInputError(f"ConvergenceCriterion layout = {layout!r}; allowed: an InterfaceLayout")
        self.layout = layout
        if isinstance(tolerances, Tolerance):
            default, tolerances = tolerances, {}
        tolerances = dict(tolerances or {})
        unknown = sorted(set(tolerances) - set(layout.names))
        if unknown:
            raise AccelerationInputError(
                f"tolerances for unknown quantity {unknown}; allowed: {', '.join(layout.names)}"
            )
        self.tolerances = {}
        for name in layout.names:
            tol = tolerances.get(name, default)
            if isinstance(tol, dict):
                try:
                    tol = Tolerance(**tol)
                except TypeError as err:
                    raise AccelerationInputError(f"tolerances[{name!r}] = {tol!r}; allowed keys: atol, rtol") from err
            elif not isinstance(tol, Tolerance):
                raise AccelerationInputError(
                    f"tolerances[{name!r}] = {tol!r}; allowed: a Tolerance or {{'atol': .., 'rtol': ..}}"
                )
            self.tolerances[name] = tol
        self._atol = np.array([self.tolerances[n].atol for n in layout.names])
        self._rtol = np.array([self.tolerances[n].rtol for n in layout.names])

    def check(self, x: ArrayLike, x_tilde: ArrayLike) -> ConvergenceCheck:
        """Compare ``||x~_q - x_q||`` with ``atol_q + rtol_q ||x~_q||`` for every quantity."""
        x = self.layout.check_vector(x, "x")
        x_tilde = self.layout.check_vector(x_tilde, "x_tilde")
        residual = self.layout.norms(x_tilde - x)
        limit = self._atol + self._rtol * self.layout.norms(x_tilde)
        names = self.layout.names
        # an overflowing norm (inf <= inf) must not pass for convergence
        converged = bool(np.all(np.isfinite(residual)) and np.all(residual <= limit))
        return ConvergenceCheck(converged, dict(zip(names, residual.tolist())), dict(zip(names, limit.tolist())))


@dataclass
class FixedPointResult:
    """What :func:`solve_step` found: the last evaluated pair and the history of the step."""

    x: np.ndarray  #: last input evaluated
    x_tilde: np.ndarray  #: its output H(x); the coupled state corresponds to this pair
    converged: bool
    evaluations: int  #: calls of H in the step (the implicit strategy's "iterations per step")
    history: list = field(default_factory=list)  #: residual norms per evaluation, ``{quantity: ||r_q||}``

    @property
    def updates(self) -> int:
        """Accelerator updates made (one fewer than the evaluations when converged)."""
        return self.evaluations - 1 if self.converged else self.evaluations


def solve_step(
    operator: Callable[[np.ndarray], ArrayLike],
    x0: ArrayLike,
    acceleration: Acceleration,
    criterion: ConvergenceCriterion,
    max_evaluations: int,
) -> FixedPointResult:
    """Iterate ``x = operator(x)`` for one coupling step with ``acceleration`` and ``criterion``.

    Follows the protocol the implicit strategy uses (``begin_step``, ``update`` per non-converged
    evaluation, ``end_step`` with the last pair); the strategy adds FMU rollback around
    ``operator``. Returns without raising when ``max_evaluations`` is reached (``converged`` False):
    the policy for that is the caller's.
    """
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, int) or max_evaluations < 1:
        raise AccelerationInputError(f"max_evaluations = {max_evaluations!r}; allowed: an integer >= 1")
    acceleration.begin_step()
    x = np.array(x0, dtype=float)
    history = []
    converged = False
    for evaluation in range(1, max_evaluations + 1):
        x_tilde = np.asarray(operator(x.copy()), dtype=float)
        outcome = criterion.check(x, x_tilde)
        history.append(outcome.residual_norms)
        if outcome.converged:
            converged = True
            break
        if evaluation < max_evaluations:
            x = acceleration.update(x, x_tilde)
    acceleration.end_step(converged, x, x_tilde)
    return FixedPointResult(x, x_tilde, converged, evaluation, history)
