"""Convergence accelerators for the implicit (strongly coupled) strategy.

Pure numerics on interface vectors: no FMI, no files. The implicit strategy solves the interface
fixed point ``x = H(x)`` of every coupling step (the seed paper's staggered algorithm, Fig. 4,
coupling eq. (28) to the gas, iterated until the interface converges) and asks an accelerator for
each next input.

- :data:`ACCELERATIONS`: name -> class, each with ``options`` declared as
  :class:`cosim.spec.Scalar` and the protocol ``begin_step()``,
  ``update(x, x_tilde) -> x_next``, ``end_step(converged, x=None, x_tilde=None)``
  (:mod:`.base`); ``copy.deepcopy`` of one is cheap and replays a step bit-identically.
- :class:`InterfaceLayout` / :class:`Quantity`: which slice of ``x`` is which physical quantity.
- :data:`SCALINGS`: per-quantity scalings of the inner products (:mod:`.scaling`).
- :class:`ConvergenceCriterion`: per-quantity ``||r_q|| <= atol_q + rtol_q ||x~_q||``;
  :func:`solve_step`: a one-step driver following the protocol.

Example
-------
>>> layout = InterfaceLayout((Quantity("displacement", 1, 1e-3), Quantity("force", 1, 1e3)))
>>> acc = ACCELERATIONS["iqn-ils"](layout, reuse=2)
>>> criterion = ConvergenceCriterion(layout, {"displacement": Tolerance(atol=1e-9, rtol=1e-6)})
"""

import difflib
from typing import Any

from .base import Acceleration, check_options
from .criterion import ConvergenceCheck, ConvergenceCriterion, FixedPointResult, Tolerance, solve_step
from .iqn_ils import IQNILS, filtered_qr, independent_columns
from .layout import AccelerationInputError, InterfaceLayout, Quantity
from .relaxation import AITKEN_FIRST_ITERATION, Aitken, ConstantRelaxation, PlainFixedPoint
from .scaling import SCALINGS, Scaling

#: acceleration name -> class (tests parametrise over it; the scenario schema lists it)
ACCELERATIONS = {cls.name: cls for cls in (PlainFixedPoint, ConstantRelaxation, Aitken, IQNILS)}


def create(name: str, layout: InterfaceLayout | None = None, **options: Any) -> Acceleration:
    """``ACCELERATIONS[name](layout, **options)`` with an error naming the allowed names."""
    if name not in ACCELERATIONS:
        near = difflib.get_close_matches(str(name), list(ACCELERATIONS), n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise AccelerationInputError(
            f"acceleration = {name!r} is not known; allowed: {', '.join(map(repr, ACCELERATIONS))}{hint}"
        )
    return ACCELERATIONS[name](layout, **options)


__all__ = [
    "ACCELERATIONS",
    "SCALINGS",
    "AITKEN_FIRST_ITERATION",
    "Acceleration",
    "AccelerationInputError",
    "Aitken",
    "ConstantRelaxation",
    "ConvergenceCheck",
    "ConvergenceCriterion",
    "FixedPointResult",
    "IQNILS",
    "InterfaceLayout",
    "PlainFixedPoint",
    "Quantity",
    "Scaling",
    "Tolerance",
    "check_options",
    "create",
    "filtered_qr",
    "independent_columns",
    "solve_step",
]
