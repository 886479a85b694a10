"""Per-quantity scaling of the interface vector for the accelerators' inner products.

Why: an FSI interface vector mixes quantities of very different magnitudes (a piston displacement
~1e-3 m, a force ~1e3 N). Aitken's relaxation factor and IQN-ILS's least-squares problem are built
from Euclidean inner products of residuals; unscaled, the force dominates them completely and the
displacement is ignored, and the result changes when a quantity's unit changes. As preCICE does per
data set, each quantity ``q`` gets a scale ``s_q`` and the accelerators use the weighted inner
product ``<a, b>_S = sum_q <a_q, b_q> / s_q**2``. Only the inner products are weighted: the stored
difference vectors and the returned iterate stay in physical units, so a scale may change from one
step to the next without invalidating reused IQN-ILS columns.

When ``s_q`` is a norm of quantity ``q`` itself (``value``, ``residual``), changing the unit of
``q`` by a factor multiplies ``s_q`` by the same factor and the accelerated iterates transform
exactly (to round-off): the iteration is unit-invariant. The adaptive scalings measure at the
first update of every coupling step and keep the scale for the whole step; a measure that is zero
or not finite (a piston at rest) keeps the previous scale, initially the quantity's nominal
``Quantity.scale``.

Registry: :data:`SCALINGS` maps a name to a class; each instance belongs to one accelerator.
"""

from __future__ import annotations

import numpy as np

from .layout import InterfaceLayout

#: below this a measured norm is treated as "no information" (it would overflow the weights)
_TINY = 1e-150


class Scaling:
    """Base: holds the current per-quantity scales ``s_q``; subclasses say how they are measured."""

    name = ""
    summary = ""

    def __init__(self, layout: InterfaceLayout) -> None:
        self.layout = layout
        self.scales = self._initial_scales()
        self._weights = layout.per_component(1.0 / self.scales)
        self._measured_this_step = False

    def _initial_scales(self) -> np.ndarray:
        return self.layout.nominal_scales

    def begin_step(self) -> None:
        self._measured_this_step = False

    def observe(self, x: np.ndarray, x_tilde: np.ndarray) -> None:
        """Called with every pair an accelerator sees; measures on the first pair of a step."""
        if self._measured_this_step:
            return
        self._measured_this_step = True
        measured = self._measure(x, x_tilde)
        if measured is None:
            return
        usable = np.isfinite(measured) & (measured > _TINY)
        self.scales = np.where(usable, measured, self.scales)
        self._weights = self.layout.per_component(1.0 / self.scales)

    def _measure(self, x, x_tilde):
        """Per-quantity norms to become the new scales, or None to keep the current ones."""
        return None

    @property
    def weights(self) -> np.ndarray:
        """Per-component weights ``1 / s_q``: an inner product ``<a, b>_S`` is ``(w a) . (w b)``."""
        return self._weights


class NoScaling(Scaling):
    """All scales 1: plain Euclidean inner products (as Kratos's accelerators do)."""

    name = "none"
    summary = "no scaling: plain Euclidean inner products (Kratos CoSimulation)"

    def _initial_scales(self):
        return np.ones(len(self.layout.quantities))


class ConstantScaling(Scaling):
    """The nominal magnitudes ``Quantity.scale`` given by the user (preCICE ``constant``)."""

    name = "constant"
    summary = "fixed scales: each quantity's nominal magnitude Quantity.scale (preCICE 'constant')"


class ValueScaling(Scaling):
    """``s_q`` = the largest ``||x~_q||`` met at the first update of any step so far.

    A magnitude rather than the instantaneous value: a quantity passing through zero (a piston
    velocity reversing) would otherwise get an enormous weight for that step and dominate the
    inner products. Like preCICE's ``value`` preconditioner otherwise.
    """

    name = "value"
    summary = "s_q = largest ||x~_q|| met at the first update of a step so far (cf. preCICE 'value'); unit-invariant"

    def __init__(self, layout: InterfaceLayout) -> None:
        super().__init__(layout)
        self._largest = np.zeros(len(layout.quantities))

    def _measure(self, x, x_tilde):
        self._largest = np.fmax(self._largest, self.layout.norms(x_tilde))
        return self._largest


class ResidualScaling(Scaling):
    """``s_q = ||r_q||`` at the first update of each step (preCICE ``residual``): balanced residuals."""

    name = "residual"
    summary = "s_q = ||x~_q - x_q|| at the first update of each step (preCICE 'residual'); unit-invariant"

    def _measure(self, x, x_tilde):
        return self.layout.norms(x_tilde - x)


#: scaling name -> class
SCALINGS = {cls.name: cls for cls in (NoScaling, ConstantScaling, ValueScaling, ResidualScaling)}
