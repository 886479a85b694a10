"""Smoothing kernels W(r, h) in d = 1, 2, 3 dimensions: the registry :data:`KERNELS`.

It maps a name to a small class carrying the kernel's integer id (the compiled functions,
:mod:`fluid.kernel_functions`, take it, so that one compiled pair loop serves every kernel), its
support radius in units of h and a Python-level evaluator used by tests.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .arrays import FloatArray
from .params import Param
from .relocated import forward

QUARTIC_ID = 0
GAUSSIAN_ID = 1
WIDE_GAUSSIAN_ID = 2

# Support radius in units of h: W = 0 for r > SUPPORT * h.  The Gaussian is truncated at 3h,
# where it has fallen to e^-9 ~ 1.2e-4 of its peak; the wide one at 3.5h (e^-12.25 ~ 4.8e-6).
QUARTIC_SUPPORT = 2.0
GAUSSIAN_SUPPORT = 3.0
WIDE_GAUSSIAN_SUPPORT = 3.5


def __getattr__(name: str) -> Any:
    """The compiled kernel functions live in :mod:`fluid.kernel_functions`."""
    return forward(__name__, "kernel_functions", name)


class Kernel:
    """Base of the kernel registry entries."""

    KERNEL_ID = -1
    SUPPORT = 0.0
    PARAMS: tuple[Param, ...] = ()

    @classmethod
    def evaluate(cls, r: npt.ArrayLike, h: npt.ArrayLike, dim: int = 1) -> tuple[FloatArray, FloatArray]:
        """W and dW/dr at distances ``r`` for smoothing lengths ``h`` (broadcast arrays)."""
        if dim not in (1, 2, 3):
            raise ValueError(f"dim = {dim!r}: allowed are 1, 2, 3")
        rs, hs = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(h, dtype=float))
        r_flat, h_flat = np.ascontiguousarray(rs).ravel(), np.ascontiguousarray(hs).ravel()
        w, dw = np.empty_like(r_flat), np.empty_like(r_flat)
        from .compiled import kernel_values  # noqa: PLC0415 - compiled imports this module

        kernel_values(cls.KERNEL_ID, r_flat, h_flat, dim, w, dw)
        return w.reshape(rs.shape), dw.reshape(rs.shape)


class QuarticKernel(Kernel):
    """Fourth-degree polynomial kernel of Liu, Liu & Lam, eq. (12); support 2h."""

    KERNEL_ID = QUARTIC_ID
    SUPPORT = QUARTIC_SUPPORT


class GaussianKernel(Kernel):
    """Gaussian kernel exp(-(r/h)^2)/(pi^(d/2) h^d), truncated at 3h."""

    KERNEL_ID = GAUSSIAN_ID
    SUPPORT = GAUSSIAN_SUPPORT


class WideGaussianKernel(Kernel):
    """Gaussian kernel exp(-(r/h)^2)/(pi^(d/2) h^d), truncated at 3.5h.

    Why: truncated at 3h, the Gaussian's gradient is not consistent: the first moment of its
    derivative, the integral of x dW/dx, is -(erf(3) - 6 e^-9 / sqrt(pi)) = -(1 - 4.4e-4) in 1D
    instead of -1, so every pressure force is ~4e-4 too weak: on Sod the velocity behind the
    shock keeps a relative error of that size that does not converge, and the shock and its
    reflection from a wall fall behind.  Truncated at 3.5h the moment is within 2e-5 of -1 and
    the plateau error converges, for a third more pairs (docs/measurements/fluid.md, "Contacts
    and walls").
    """

    KERNEL_ID = WIDE_GAUSSIAN_ID
    SUPPORT = WIDE_GAUSSIAN_SUPPORT


KERNELS = {"quartic": QuarticKernel, "gaussian": GaussianKernel, "wide_gaussian": WideGaussianKernel}
