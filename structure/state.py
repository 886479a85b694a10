"""The complete state of an HHT-α integration, as an immutable value.

HHT-α is a one-step method on the triple (q, q̇, q̈): the acceleration is part of the state (for
α ≠ 0 it is *not* the equilibrium acceleration of (q, q̇)), so a checkpoint that forgets it does not
restore the solver. ``StructureState`` holds all of it plus the work accumulated since the initial
state, so that rollback is simply keeping an old value.

q, v and a are stored in one contiguous read-only array: building or copying a state is a single
allocation, which matters when an FMU creates one per communication step.
"""

from typing import ClassVar

import numpy as np

from .arrays import ArrayLike, FloatArray
from .errors import StructureInputError
from .validation import real_scalar, real_vector


class StructureState:
    """Time, displacement, velocity and acceleration of the structure (immutable).

    Parameters
    ----------
    t : float
        Time [s].
    q, v, a : array_like
        Generalised displacements, velocities and accelerations of eq. (28) (equal lengths; a
        scalar is accepted for one degree of freedom). They are copied.
    load_work : float, optional
        Work done by the load Q since the initial state [J], trapezoidal rule per step.
    damping_work : float, optional
        Energy dissipated by the model's damping since the initial state [J], same rule.

    Notes
    -----
    ``q``, ``v`` and ``a`` are read-only views; attributes cannot be reassigned. Two states are
    equal when every number is bit-identical, which is what a rollback test wants to assert.
    """

    __slots__ = ("_t", "_x", "_n", "_load_work", "_damping_work")

    _t: float
    _x: FloatArray
    _n: int
    _load_work: float
    _damping_work: float

    def __init__(
        self, t: float, q: ArrayLike, v: ArrayLike, a: ArrayLike, load_work: float = 0.0, damping_work: float = 0.0
    ) -> None:
        time = real_scalar("t", t)
        q_array = np.array(q, dtype=float, ndmin=1)
        if q_array.ndim != 1 or q_array.shape[0] == 0:
            raise StructureInputError("q", f"an array of shape {q_array.shape}", "must be a non-empty vector")
        n = q_array.shape[0]
        x = np.concatenate((real_vector("q", q_array, n), real_vector("v", v, n), real_vector("a", a, n)))
        self._set(time, x, n, real_scalar("load_work", load_work), real_scalar("damping_work", damping_work))

    @classmethod
    def _from_stacked(cls, t: float, x: FloatArray, n: int, load_work: float, damping_work: float) -> "StructureState":
        """Wrap a freshly computed stacked vector [q, v, a] without copying (the caller gives it up)."""
        state = object.__new__(cls)
        state._set(t, x, n, load_work, damping_work)
        return state

    def _set(self, t: float, x: FloatArray, n: int, load_work: float, damping_work: float) -> None:
        x.flags.writeable = False
        object.__setattr__(self, "_t", t)
        object.__setattr__(self, "_x", x)
        object.__setattr__(self, "_n", n)
        object.__setattr__(self, "_load_work", load_work)
        object.__setattr__(self, "_damping_work", damping_work)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"StructureState is immutable: cannot set {name!r}; build a new state instead")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"StructureState is immutable: cannot delete {name!r}")

    @property
    def t(self) -> float:
        return self._t

    @property
    def q(self) -> FloatArray:
        return self._x[: self._n]

    @property
    def v(self) -> FloatArray:
        return self._x[self._n : 2 * self._n]

    @property
    def a(self) -> FloatArray:
        return self._x[2 * self._n :]

    @property
    def n_dof(self) -> int:
        return self._n

    @property
    def load_work(self) -> float:
        return self._load_work

    @property
    def damping_work(self) -> float:
        return self._damping_work

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StructureState):
            return NotImplemented
        return (
            self._t == other._t
            and self._n == other._n
            and self._load_work == other._load_work
            and self._damping_work == other._damping_work
            and bool(np.array_equal(self._x, other._x))
        )

    # Equality compares the arrays bit by bit; a state is not hashable (declared for type checkers).
    __hash__: ClassVar[None] = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"StructureState(t={self._t!r}, q={self.q.tolist()!r}, v={self.v.tolist()!r}, "
            f"a={self.a.tolist()!r}, load_work={self._load_work!r}, damping_work={self._damping_work!r})"
        )

    # An immutable value needs no copying; pickling rebuilds it through the validating constructor.
    def __copy__(self) -> "StructureState":
        return self

    def __deepcopy__(self, memo: dict[int, object]) -> "StructureState":
        return self

    def __reduce__(self) -> tuple[type["StructureState"], tuple[object, ...]]:
        return (
            StructureState,
            (self._t, self.q.copy(), self.v.copy(), self.a.copy(), self._load_work, self._damping_work),
        )
