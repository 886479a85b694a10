"""Checks of user-supplied numbers; every failure names the parameter, the value, what is allowed.

Used when objects are built, never in the time-stepping hot path.
"""

import math
import numbers

import numpy as np

from .arrays import ArrayLike, FloatArray
from .errors import StructureInputError

# Symmetry and definiteness are judged relative to the matrix's own size: a relative asymmetry of
# 1e-12 is round-off from assembling the matrix; anything larger is a modelling mistake.
SYMMETRY_RTOL = 1e-12
# Eigenvalues are computed to about n·eps·‖A‖; a "positive semi-definite" matrix may show negative
# eigenvalues of that size and must still be accepted.
EIGENVALUE_RTOL_PER_DOF = 10 * np.finfo(float).eps


def real_scalar(name: str, value: object) -> float:
    """Return ``value`` as a finite float or raise naming ``name``."""
    if type(value) is float and math.isfinite(value):
        return value
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise StructureInputError(name, repr(value), "must be a real number")
    value = float(value)
    if not math.isfinite(value):
        raise StructureInputError(name, value, "must be finite")
    return value


def positive_scalar(name: str, value: object) -> float:
    value = real_scalar(name, value)
    if value <= 0.0:
        raise StructureInputError(name, value, "must be > 0")
    return value


def non_negative_scalar(name: str, value: object) -> float:
    value = real_scalar(name, value)
    if value < 0.0:
        raise StructureInputError(name, value, "must be >= 0")
    return value


def positive_int(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise StructureInputError(name, repr(value), "must be an integer >= 1")
    if value < 1:
        raise StructureInputError(name, value, "must be an integer >= 1")
    return int(value)


def real_vector(name: str, value: ArrayLike, n_dof: int) -> FloatArray:
    """Return ``value`` as a finite float vector of length ``n_dof`` (a scalar is accepted for one DOF)."""
    try:
        array = np.array(value, dtype=float, ndmin=1)
    except (TypeError, ValueError):
        raise StructureInputError(name, repr(value), f"must be {n_dof} real number(s)") from None
    if array.ndim != 1 or array.shape[0] != n_dof:
        raise StructureInputError(
            name, f"an array of shape {array.shape}", f"must have shape ({n_dof},) to match the model's {n_dof} DOF(s)"
        )
    if not np.all(np.isfinite(array)):
        raise StructureInputError(name, array.tolist(), "must be finite")
    return array


def square_matrix(name: str, value: ArrayLike, n_dof: int | None = None) -> FloatArray:
    """Return ``value`` as a finite square float matrix (of size ``n_dof`` if given)."""
    try:
        matrix = np.array(value, dtype=float, ndmin=2)
    except (TypeError, ValueError):
        raise StructureInputError(name, repr(value), "must be a square matrix of real numbers") from None
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1] or matrix.shape[0] == 0:
        raise StructureInputError(name, f"an array of shape {matrix.shape}", "must be a non-empty square matrix")
    if n_dof is not None and matrix.shape[0] != n_dof:
        raise StructureInputError(
            name, f"a {matrix.shape[0]}x{matrix.shape[1]} matrix", f"must be {n_dof}x{n_dof} to match the mass matrix"
        )
    if not np.all(np.isfinite(matrix)):
        raise StructureInputError(name, "a matrix with non-finite entries", "all entries must be finite")
    return matrix


def symmetric_matrix(name: str, matrix: FloatArray) -> FloatArray:
    """Check symmetry to round-off and return the exactly symmetric part."""
    scale = float(np.max(np.abs(matrix)))
    asymmetry = float(np.max(np.abs(matrix - matrix.T)))
    if asymmetry > SYMMETRY_RTOL * scale:
        raise StructureInputError(
            name,
            f"a matrix with max|A - A^T| = {asymmetry:.3g}",
            f"must be symmetric (allowed asymmetry <= {SYMMETRY_RTOL:g} * max|A| = {SYMMETRY_RTOL * scale:.3g})",
        )
    # Exact symmetry makes the discrete energy identities hold to round-off.
    return 0.5 * (matrix + matrix.T)


def definite_matrix(name: str, matrix: FloatArray, strict: bool) -> FloatArray:
    """Check (semi-)definiteness of a symmetric matrix through its extreme eigenvalues."""
    eigenvalues = np.linalg.eigvalsh(matrix)
    smallest, largest = float(eigenvalues[0]), float(np.max(np.abs(eigenvalues)))
    round_off = EIGENVALUE_RTOL_PER_DOF * matrix.shape[0] * largest
    if strict and smallest <= round_off:
        raise StructureInputError(
            name,
            f"a matrix with smallest eigenvalue {smallest:.6g}",
            "must be positive definite (all eigenvalues > 0)",
        )
    if not strict and smallest < -round_off:
        raise StructureInputError(
            name,
            f"a matrix with smallest eigenvalue {smallest:.6g}",
            "must be positive semi-definite (all eigenvalues >= 0)",
        )
    return matrix
