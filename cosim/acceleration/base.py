"""What every interface accelerator is: options as data, one step protocol, cheap copies.

The implicit strategy solves, within each coupling step, the interface fixed point ``x = H(x)``
(``H`` = run the fluid with wall input ``x``, then the structure, read back the interface), with
residual ``r = H(x) - x = x~ - x``. An accelerator turns the pair ``(x, x~)`` into the next input:

.. code-block:: python

    acc = ACCELERATIONS["iqn-ils"](layout, reuse=2)
    for each coupling step:
        saved = copy.deepcopy(acc)          # with the FMU states, to replay the step identically
        acc.begin_step()
        x = predictor
        for k in range(max_iterations):
            x_tilde = H(x)                  # restore FMUs, advance fluid and structure
            converged, norms = criterion.check(x, x_tilde)
            if converged:
                break
            x = acc.update(x, x_tilde)
        acc.end_step(converged, x, x_tilde)

``update`` never mutates its arguments and returns a fresh array. All state is a few small numpy
arrays and lists, so ``copy.deepcopy`` is cheap and a replayed step gives bit-identical iterates.

Options are declared as :class:`cosim.spec.Scalar` (type, default, range, doc), the same
language as the coupling strategies' options, so the scenario schema lists and validates them.
"""

from __future__ import annotations

import difflib
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..spec import ABSENT, Problems, Scalar
from .layout import AccelerationInputError, InterfaceLayout
from .scaling import SCALINGS

#: the ``scaling`` option shared by the accelerators that take inner products
SCALING = Scalar(
    str, "value", "per-quantity scaling of the inner products (registry SCALINGS)", choices=tuple(SCALINGS)
)


def check_options(owner: str, specs: dict, given: dict) -> dict:
    """Validate ``given`` against ``specs``, fill defaults; raise one error listing every problem."""
    problems = Problems()
    for key in given:
        if key not in specs:
            near = difflib.get_close_matches(str(key), list(specs), n=1, cutoff=0.6)
            hint = f"did you mean {near[0]!r}? " if near else ""
            allowed = ", ".join(specs) if specs else "(none)"
            problems.add(key, f"unknown option (value {given[key]!r}); {hint}allowed options: {allowed}")
    resolved = {}
    for key, spec in specs.items():
        value = spec.check(given[key], key, problems) if key in given else spec.default
        if value is not ABSENT:
            resolved[key] = value
    if problems:
        raise AccelerationInputError(f"{owner}: " + "; ".join(problems))
    return resolved


class Acceleration:
    """Base class. Subclasses set ``name``, ``summary``, ``options`` and implement :meth:`_update`.

    Parameters
    ----------
    layout : InterfaceLayout or None
        The quantities of the interface vector. ``None``: one quantity named ``"x"``, sized by the
        first vector given to :meth:`update`.
    **options
        Values for the keys of ``options``; unknown keys and values out of range raise
        :class:`AccelerationInputError` naming the option, the value and what is allowed.
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    options: ClassVar[dict] = {}

    def __init__(self, layout: InterfaceLayout | None = None, **options: Any) -> None:
        if layout is not None and not isinstance(layout, InterfaceLayout):
            raise AccelerationInputError(f"{self.name}: layout = {layout!r}; allowed: an InterfaceLayout or None")
        resolved = check_options(f"acceleration {self.name!r}", self.options, options)
        for key, value in resolved.items():
            setattr(self, key, value)
        problems = self._check_relations()
        if problems:
            raise AccelerationInputError(f"acceleration {self.name!r}: " + "; ".join(problems))
        self.layout = None
        self._scaling = None  # the Scaling object; the option ``scaling`` holds its name
        if layout is not None:
            self._adopt_layout(layout)
        self._in_step = False
        self.updates_in_step = 0
        self.steps_completed = 0

    # --- hooks for subclasses -------------------------------------------------------------
    def _check_relations(self) -> list[str]:
        """Problems involving several options (each a readable line); empty when consistent."""
        return []

    def _update(self, x: np.ndarray, x_tilde: np.ndarray, r: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _begin_step(self) -> None:
        pass

    def _end_step(self, converged: bool, x: np.ndarray | None, x_tilde: np.ndarray | None) -> None:
        pass

    # --- protocol -------------------------------------------------------------------------
    def begin_step(self) -> None:
        """Start the iterations of a new coupling step."""
        if self._in_step:
            raise RuntimeError(
                f"acceleration {self.name!r}: begin_step() called twice without end_step(); "
                "to repeat a step, restore a copy taken before its begin_step()"
            )
        self._in_step = True
        self.updates_in_step = 0
        if self._scaling is not None:
            self._scaling.begin_step()
        self._begin_step()

    def update(self, x: ArrayLike, x_tilde: ArrayLike) -> np.ndarray:
        """Next input of the fixed-point operator from the input ``x`` and its output ``x~ = H(x)``."""
        if not self._in_step:
            raise RuntimeError(f"acceleration {self.name!r}: update() called outside a step; call begin_step() first")
        if self.layout is None:
            self._adopt_layout(InterfaceLayout.single(np.size(x)))
        x = self.layout.check_vector(x, "x")
        x_tilde = self.layout.check_vector(x_tilde, "x_tilde")
        if self._scaling is not None:
            self._scaling.observe(x, x_tilde)
        x_next = self._update(x, x_tilde, x_tilde - x)
        self.updates_in_step += 1
        return x_next

    def end_step(self, converged: bool, x: ArrayLike | None = None, x_tilde: ArrayLike | None = None) -> None:
        """Close the step. ``converged=False`` means the step was accepted without converging.

        ``x, x_tilde``: the last evaluated pair (the one that met the criterion), optional; an
        accelerator that learns from it (IQN-ILS with ``include_final_iterate``) uses it.
        """
        if not self._in_step:
            raise RuntimeError(f"acceleration {self.name!r}: end_step() called outside a step")
        if (x is None) != (x_tilde is None):
            raise AccelerationInputError(f"acceleration {self.name!r}: end_step() needs both x and x_tilde or neither")
        if x is not None:
            if self.layout is None:
                self._adopt_layout(InterfaceLayout.single(np.size(x)))
            x = self.layout.check_vector(x, "x")
            x_tilde = self.layout.check_vector(x_tilde, "x_tilde")
        self._end_step(bool(converged), x, x_tilde)
        self._in_step = False
        self.steps_completed += 1

    @property
    def weights(self) -> np.ndarray | None:
        """Per-component inner-product weights ``1/s_q`` (None before the layout is known)."""
        if self.layout is None:
            return None
        return self._scaling.weights if self._scaling is not None else np.ones(self.layout.size)

    def diagnostics(self) -> dict:
        """What the last update did (relaxation factor, columns used), for residual histories."""
        return {}

    def settings(self) -> dict:
        """The resolved options (for results attributes and run summaries)."""
        return {key: getattr(self, key) for key in self.options}

    def _adopt_layout(self, layout: InterfaceLayout) -> None:
        self.layout = layout
        if "scaling" in self.options:
            self._scaling = SCALINGS[self.scaling](layout)

    def __repr__(self) -> str:
        opts = ", ".join(f"{k}={v!r}" for k, v in self.settings().items())
        return f"{type(self).__name__}({opts})"
