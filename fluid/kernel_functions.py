"""Compiled smoothing kernels W(r, h) and dW/dr in d = 1, 2, 3; the registry is :mod:`fluid.kernels`.

The compiled functions take an integer kernel id so one compiled pair loop serves every kernel
(numba cannot cache functions that receive other compiled functions as arguments cheaply).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .arrays import FloatArray
from .kernels import GAUSSIAN_SUPPORT, QUARTIC_ID, QUARTIC_SUPPORT, WIDE_GAUSSIAN_ID, WIDE_GAUSSIAN_SUPPORT

LOG2_E = 1.4426950408889634
# ln 2 split so that m * LN2_HIGH is exact for the m of exp_negative (Cody & Waite)
LN2_HIGH = 6.93147180369123816490e-01
LN2_LOW = 1.90821492927058770002e-10
#: 2^-m, m = 0 .. 63 (exp_negative's scale)
POWERS_OF_HALF = np.array([2.0**-m for m in range(64)])
#: the 1D Gaussian's normalisation for h = 1, 1 / sqrt(pi)
GAUSSIAN_UNIT_NORM = 1.0 / math.sqrt(math.pi)


@njit(cache=True)
def quartic_norm(h: float, dim: int) -> float:
    """c_d of the 4th-degree kernel, eq. (12): 1/h, 15/(7 pi h^2), 315/(208 pi h^3)."""
    if dim == 1:
        return 1.0 / h
    if dim == 2:
        return 15.0 / (7.0 * math.pi * h * h)
    return 315.0 / (208.0 * math.pi * h * h * h)


@njit(cache=True)
def gaussian_norm(h: float, dim: int) -> float:
    """Normalisation 1 / (pi^(d/2) h^d) of the Gaussian kernel (Monaghan 1985, ref. [2])."""
    return 1.0 / (math.pi ** (0.5 * dim) * h**dim)


@njit(cache=True)
def kernel_w_dw(kernel_id: int, r: float, h: float, dim: int) -> tuple[float, float]:
    """Kernel value W(r, h) and radial derivative dW/dr, eqs. (8), (9), (12).

    Parameters
    ----------
    kernel_id : int
        :data:`QUARTIC_ID`, :data:`GAUSSIAN_ID` or :data:`WIDE_GAUSSIAN_ID`.
    r : float
        Distance |x_i - x_j| >= 0.
    h : float
        Smoothing length of the pair.
    dim : int
        Space dimension 1, 2 or 3.
    """
    q = r / h
    if kernel_id == QUARTIC_ID:
        if q >= QUARTIC_SUPPORT:
            return 0.0, 0.0
        c = quartic_norm(h, dim)
        w = c * (2.0 / 3.0 - 9.0 / 8.0 * q * q + 19.0 / 24.0 * q * q * q - 5.0 / 32.0 * q * q * q * q)
        dw = c / h * (-9.0 / 4.0 * q + 19.0 / 8.0 * q * q - 5.0 / 8.0 * q * q * q)
        return w, dw
    if q >= (WIDE_GAUSSIAN_SUPPORT if kernel_id == WIDE_GAUSSIAN_ID else GAUSSIAN_SUPPORT):
        return 0.0, 0.0
    w = gaussian_norm(h, dim) * math.exp(-q * q)
    return w, -2.0 * q / h * w


@njit(cache=True)
def kernel_values(
    kernel_id: int, r: FloatArray, h: FloatArray, dim: int, w_out: FloatArray, dw_out: FloatArray
) -> None:
    """Vectorised :func:`kernel_w_dw` over arrays ``r`` and ``h`` (tests, interpolation)."""
    for k in range(r.shape[0]):
        w_out[k], dw_out[k] = kernel_w_dw(kernel_id, r[k], h[k], dim)


@njit(cache=True)
def exp_negative(t: float) -> float:
    """exp(-t) for 0 <= t < 44: exp(-t) = 2^-m exp(-r) with m = round(t / ln 2) and
    |r| <= ln 2 / 2 (Cody–Waite reduction), exp(-r) by its Taylor polynomial to degree 13
    (truncation below 1e-17).

    Within 5e-16 relative of libm's exp (tested), and, unlike a call to it, the compiler can
    vectorise a loop of it: measured at 3204 particles, the Gaussian pair kernel loop in 24 us
    instead of 42-70 us.
    """
    m = np.int64(t * LOG2_E + 0.5)
    x = m * LN2_HIGH - t + m * LN2_LOW  # -r
    e = 1.0 + x * (
        1.0
        + x
        * (
            1.0 / 2
            + x
            * (
                1.0 / 6
                + x
                * (
                    1.0 / 24
                    + x
                    * (
                        1.0 / 120
                        + x
                        * (
                            1.0 / 720
                            + x
                            * (
                                1.0 / 5040
                                + x
                                * (
                                    1.0 / 40320
                                    + x
                                    * (
                                        1.0 / 362880
                                        + x
                                        * (
                                            1.0 / 3628800
                                            + x * (1.0 / 39916800 + x * (1.0 / 479001600 + x * (1.0 / 6227020800)))
                                        )
                                    )
                                )
                            )
                        )
                    )
                )
            )
        )
    )
    return e * POWERS_OF_HALF[m]
