"""The array types of the fluid package: particle fields, index arrays and flags."""

from typing import TypeVar

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]  #: a particle field (x, v, e, rho, h, ...) or a float table
IntArray = npt.NDArray[np.int64]  #: particle or pair indices, counts, ranks
BoolArray = npt.NDArray[np.bool_]  #: per-wall or per-particle flags
Int32Array = npt.NDArray[np.int32]  #: compact pair indices (the planar pair list)
FloatT = TypeVar("FloatT", float, FloatArray)  #: a number or a field, the same kind in and out
