"""Interface vectors as a concatenation of named quantities (displacement, force, ...).

The implicit strategy iterates on one flat vector ``x``; the accelerators, the per-quantity
scalings and the convergence criterion need to know which slice of it is which physical quantity.
An :class:`InterfaceLayout` says that once, immutably, and is shared by all of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import CosimError, DivergenceError


class AccelerationInputError(CosimError, ValueError):
    """A parameter or an argument of the acceleration package is not allowed; the message says why."""


@dataclass(frozen=True)
class Quantity:
    """One physical quantity in the interface vector.

    Parameters
    ----------
    name : str
        Its name (``"displacement"``, ``"force"``); keys of tolerances and residual histories.
    size : int
        Number of components in the flat vector (1 for a piston).
    scale : float
        Its nominal magnitude *in its own units* (e.g. 1e-3 for a displacement in m, 1e3 for a force
        in N). Used by the ``constant`` scaling, and by the adaptive scalings until they have
        measured a non-zero norm.
    """

    name: str
    size: int = 1
    scale: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise AccelerationInputError(f"Quantity name = {self.name!r}; allowed: a non-empty string")
        if isinstance(self.size, bool) or not isinstance(self.size, (int, np.integer)) or self.size < 1:
            raise AccelerationInputError(f"Quantity {self.name!r}: size = {self.size!r}; allowed: an integer >= 1")
        ok_scale = isinstance(self.scale, (int, float, np.floating)) and not isinstance(self.scale, bool)
        if not ok_scale or not math.isfinite(self.scale) or self.scale <= 0:
            raise AccelerationInputError(
                f"Quantity {self.name!r}: scale = {self.scale!r}; "
                "allowed: a finite number > 0 (its nominal magnitude in its units)"
            )


@dataclass(frozen=True)
class InterfaceLayout:
    """The ordered quantities of the flat interface vector ``x = [x_q1, x_q2, ...]``."""

    quantities: tuple

    def __post_init__(self) -> None:
        items = tuple(q if isinstance(q, Quantity) else Quantity(*q) for q in self.quantities)
        if not items:
            raise AccelerationInputError("InterfaceLayout quantities = (); allowed: at least one Quantity")
        names = [q.name for q in items]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise AccelerationInputError(
                f"InterfaceLayout: quantity name(s) {duplicates} appear more than once; allowed: unique names"
            )
        object.__setattr__(self, "quantities", items)
        bounds, start = {}, 0
        for q in items:
            bounds[q.name] = slice(start, start + q.size)
            start += q.size
        object.__setattr__(self, "_slices", bounds)
        object.__setattr__(self, "_owner", np.repeat(np.arange(len(items)), [q.size for q in items]))

    @classmethod
    def single(cls, size: int, name: str = "x", scale: float = 1.0) -> InterfaceLayout:
        """A layout of one quantity of ``size`` components (a vector with no physical split)."""
        return cls((Quantity(name, int(size), scale),))

    def __deepcopy__(self, memo: dict[int, object]) -> InterfaceLayout:
        return self  # immutable: copies of an accelerator share it

    @property
    def size(self) -> int:
        """Length of the flat vector."""
        return int(sum(q.size for q in self.quantities))

    @property
    def names(self) -> tuple:
        return tuple(q.name for q in self.quantities)

    @property
    def slices(self) -> dict:
        """``{name: slice}`` into the flat vector."""
        return dict(self._slices)

    @property
    def nominal_scales(self) -> np.ndarray:
        """Per-quantity nominal magnitudes (``Quantity.scale``)."""
        return np.array([q.scale for q in self.quantities], dtype=float)

    def norms(self, vector: ArrayLike) -> np.ndarray:
        """Euclidean norm of each quantity's slice, in layout order (no overflow below 1.8e308)."""
        v = np.asarray(vector, dtype=float)
        out = []
        for s in self._slices.values():
            part = v[s]
            largest = float(np.max(np.abs(part)))
            # squaring 1e200 overflows: factor out the largest component first
            out.append(largest * float(np.linalg.norm(part / largest)) if 0.0 < largest < math.inf else largest)
        return np.array(out)

    def per_component(self, per_quantity: ArrayLike) -> np.ndarray:
        """Expand one value per quantity into one value per component of the flat vector."""
        return np.asarray(per_quantity, dtype=float)[self._owner]

    def check_vector(self, vector: ArrayLike, argument: str) -> np.ndarray:
        """``vector`` as a fresh 1-D float array of the layout's size; errors name ``argument``.

        Raises
        ------
        AccelerationInputError
            Wrong shape or length.
        cosim.errors.DivergenceError
            A component is NaN or infinite (names the quantity): the coupled iteration blew up.
        """
        v = np.array(vector, dtype=float).reshape(-1) if np.ndim(vector) <= 1 else None
        if v is None or v.size != self.size:
            shape = np.shape(vector)
            raise AccelerationInputError(
                f"{argument} has shape {shape}; allowed: a 1-D vector of {self.size} components ({self.describe()})"
            )
        if not np.all(np.isfinite(v)):
            bad = [n for n, s in self._slices.items() if not np.all(np.isfinite(v[s]))]
            raise DivergenceError(
                f"{argument} is not finite in quantity {', '.join(bad)}: {np.array2string(v, precision=6)}"
            )
        return v

    def describe(self) -> str:
        return ", ".join(f"{q.name}[{q.size}]" for q in self.quantities)
