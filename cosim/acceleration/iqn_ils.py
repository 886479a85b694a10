"""Interface quasi-Newton with an inverse Jacobian from a least-squares model (IQN-ILS).

Degroote, Bathe & Vierendeels (2009), "Performance of a new partitioned procedure versus a
monolithic procedure in fluid–structure interaction", Comput. Struct. 87. From the iterates of a
step it keeps the differences of residuals and of outputs,

``V = [r_k - r_{k-1}, r_{k-1} - r_{k-2}, ...]``, ``W = [x~_k - x~_{k-1}, ...]`` (newest first),

solves the least-squares problem ``c = argmin || V c + r_k ||_S`` in the weighted norm of
:mod:`.scaling`, and updates ``x_{k+1} = x~_k + W c``. That is a quasi-Newton step with the
inverse Jacobian of the residual approximated as ``W V^+ - I``, satisfying the secant equations of
every stored pair. On an n-dimensional linear map it therefore lands on the fixed point after at
most n + 1 updates (n independent columns span the space). Without columns (first update of the
first step, or of every step when ``reuse = 0``) it relaxes: ``x_1 = x_0 + initial_relaxation r_0``.

Filtering (``filter = "qr"``): the weighted columns are factorised by Gram–Schmidt (classical,
applied twice) visiting them newest first; every column whose part orthogonal to the newer kept
ones is smaller than ``filter_tolerance`` times its own norm is removed for good — the relative
("QR2") filter of Haelterman et al. (2016) that preCICE offers — and the least-squares problem is
solved with the resulting ``Q R``. With ``filter = "none"`` it calls ``numpy.linalg.lstsq`` (SVD,
minimum-norm solution for dependent columns) on all columns, as Kratos's ``iqnils.py`` does.

Reuse: the columns of the last ``reuse`` converged steps that produced any stay in ``V, W``
(Degroote's IQN-ILS(q)); the first update of a step then takes a quasi-Newton step from them
instead of relaxing. ``max_columns`` bounds the total, dropping the oldest first. A step closed
with ``converged=False`` leaves nothing for reuse: its columns may describe iterates far from the
solution, the ones that failed. ``include_final_iterate`` also stores the difference made by the
pair that met the convergence criterion (preCICE does; Kratos does not).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.linalg import solve_triangular

from ..spec import Scalar
from .base import SCALING, Acceleration
from .layout import InterfaceLayout


def filtered_qr(columns: np.ndarray, tolerance: float) -> tuple[list[int], np.ndarray, np.ndarray]:
    """QR factors of the columns kept by the relative filter, visiting the columns left to right.

    A column is dropped when it is zero or when the norm of its part orthogonal to the kept
    columns before it is ``<= tolerance`` times its norm; at most ``rows`` columns are kept.
    Classical Gram–Schmidt applied twice (orthogonal to round-off, Giraud et al. 2005).

    Returns
    -------
    kept : list of int
        Indices of the kept columns; ``columns[:, kept] = Q @ R``.
    Q : ndarray, shape (rows, len(kept))
    R : ndarray, shape (len(kept), len(kept)), upper triangular
    """
    rows, count = columns.shape
    width = min(rows, count)
    Q, R = np.zeros((rows, width)), np.zeros((width, width))
    kept = []
    for j in range(count):
        k = len(kept)
        if k == width:
            break
        v = columns[:, j]
        size = float(np.linalg.norm(v))
        if size == 0.0:
            continue
        basis = Q[:, :k]
        coefficients = basis.T @ v
        u = v - basis @ coefficients
        correction = basis.T @ u  # the second pass restores orthogonality lost to cancellation
        u -= basis @ correction
        remainder = float(np.linalg.norm(u))
        if remainder > tolerance * size:
            Q[:, k] = u / remainder
            R[:k, k] = coefficients + correction
            R[k, k] = remainder
            kept.append(j)
    k = len(kept)
    return kept, Q[:, :k], R[:k, :k]


def independent_columns(columns: np.ndarray, tolerance: float) -> list[int]:
    """Indices of the columns the relative QR filter keeps (see :func:`filtered_qr`)."""
    return filtered_qr(columns, tolerance)[0]


class IQNILS(Acceleration):
    """IQN-ILS (Degroote, Bathe & Vierendeels 2009) with QR filtering, scaling and reuse."""

    name = "iqn-ils"
    summary = "interface quasi-Newton, inverse Jacobian from least squares (Degroote et al. 2009)"
    options = {
        "initial_relaxation": Scalar(
            float, 0.1, "relaxation factor of an update that has no columns", low=0.0, low_open=True, high=1.0
        ),
        "max_columns": Scalar(int, 20, "most columns in the least-squares problem (oldest dropped first)", low=1),
        "reuse": Scalar(int, 0, "number of previous converged steps whose columns are reused", low=0),
        "filter": Scalar(
            str,
            "qr",
            "qr: relative QR filter of dependent columns; none: SVD least squares on all columns (Kratos)",
            choices=("qr", "none"),
        ),
        "filter_tolerance": Scalar(
            float,
            1e-4,
            "QR filter: drop a column whose new direction is below this fraction of its norm",
            low=0.0,
            high=1.0,
            low_open=True,
            high_open=True,
        ),
        "include_final_iterate": Scalar(
            bool, True, "store the difference made by the converged pair given to end_step (preCICE) or not (Kratos)"
        ),
        "scaling": SCALING,
    }

    def __init__(self, layout: InterfaceLayout | None = None, **options: Any) -> None:
        super().__init__(layout, **options)
        # newest first: (residual difference, output difference, index of the step it came from)
        self._columns: list[tuple[np.ndarray, np.ndarray, int]] = []
        self._last = None  # (r, x~) of the previous update in this step
        self._diagnostics = {"columns": 0, "filtered": 0, "relaxation": math.nan}

    def _begin_step(self) -> None:
        self._last = None

    def _update(self, x, x_tilde, r):
        self._push_difference(r, x_tilde)
        if not self._columns:
            self._diagnostics = {"columns": 0, "filtered": 0, "relaxation": self.initial_relaxation}
            return x + self.initial_relaxation * r
        V = np.column_stack([c[0] for c in self._columns])
        W = np.column_stack([c[1] for c in self._columns])
        w = self.weights
        weighted_V, weighted_r = w[:, None] * V, w * r
        filtered = 0
        if self.filter == "qr":
            kept, Q, R = filtered_qr(weighted_V, self.filter_tolerance)
            filtered = len(self._columns) - len(kept)
            if filtered:
                self._columns = [self._columns[j] for j in kept]
                W = W[:, kept]
            if not kept:
                self._diagnostics = {"columns": 0, "filtered": filtered, "relaxation": self.initial_relaxation}
                return x + self.initial_relaxation * r
            c = solve_triangular(R, -(Q.T @ weighted_r), check_finite=False)
        else:
            c = np.linalg.lstsq(weighted_V, -weighted_r, rcond=None)[0]
        self._diagnostics = {"columns": W.shape[1], "filtered": filtered, "relaxation": math.nan}
        return x_tilde + W @ c

    def _push_difference(self, r, x_tilde) -> None:
        if self._last is not None:
            r_last, x_tilde_last = self._last
            self._columns.insert(0, (r - r_last, x_tilde - x_tilde_last, self.steps_completed))
            del self._columns[self.max_columns :]
        self._last = (r, x_tilde)

    def _end_step(self, converged, x, x_tilde) -> None:
        step = self.steps_completed
        if converged and self.include_final_iterate and x is not None:
            self._push_difference(x_tilde - x, x_tilde)
        if not converged:
            self._columns = [c for c in self._columns if c[2] != step]
        reused_steps = sorted({c[2] for c in self._columns}, reverse=True)[: self.reuse]
        self._columns = [c for c in self._columns if c[2] in reused_steps]
        self._last = None

    @property
    def column_count(self) -> int:
        """Columns currently stored (this step's and the reused ones)."""
        return len(self._columns)

    def diagnostics(self) -> dict:
        return dict(self._diagnostics)
