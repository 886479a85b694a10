"""The array types of the structure package: float vectors and matrices, and what is accepted as input."""

from typing import Union

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]  #: a float vector (q, v, a, a load) or matrix (M, C, K)
ArrayLike = npt.ArrayLike  #: anything numpy turns into an array: a scalar, a sequence, an array
# One DOF's load travels the hot path as a plain float; several DOFs' as a vector.
Load = Union[float, FloatArray]
