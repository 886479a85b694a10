"""Structural models of eq. (28), m·q̈ + f(q, q̇) = Q, and a registry to build them by name.

A model supplies what HHT-α needs and nothing about time stepping:

- ``mass_matrix`` M (symmetric positive definite);
- ``internal_force(q, v)`` = f(q, q̇), restoring plus damping force;
- ``tangent(q, v)`` = (∂f/∂q, ∂f/∂q̇), for Newton's method;
- ``strain_energy(q)``, the potential of the restoring force (zero at q = 0);
- ``damping_force(q, v)``, the dissipative part of f, whose work is reported separately.

A ``LinearModel`` (f = C·q̇ + K·q with constant matrices) lets the stepper precompute a step once
per step size instead of iterating.
"""

import inspect
from typing import Callable, SupportsFloat

import numpy as np

from .arrays import ArrayLike, FloatArray
from .errors import StructureInputError
from .validation import (
    definite_matrix,
    non_negative_scalar,
    positive_scalar,
    real_scalar,
    square_matrix,
    symmetric_matrix,
)


def _read_only(array: FloatArray) -> FloatArray:
    copy = np.array(array, dtype=float)
    copy.flags.writeable = False
    return copy


def _mass_matrix(value: ArrayLike) -> FloatArray:
    mass = symmetric_matrix("M (mass matrix)", square_matrix("M (mass matrix)", value))
    return _read_only(definite_matrix("M (mass matrix)", mass, strict=True))


class StructuralModel:
    """Base class of the models: holds the mass matrix, defines the interface.

    A one-DOF model may also define ``evaluate_one_dof(q, v) -> (f, k_t, c_t, f_damping)`` on
    plain floats; the stepper then runs Newton's method in floats, several times faster.
    """

    evaluate_one_dof: Callable[[float, float], tuple[float, float, float, float]] | None = None

    def __init__(self, mass_matrix: ArrayLike) -> None:
        self._mass = _mass_matrix(mass_matrix)

    @property
    def n_dof(self) -> int:
        return self._mass.shape[0]

    @property
    def mass_matrix(self) -> FloatArray:
        return self._mass

    def equilibrium_acceleration(self, q: FloatArray, v: FloatArray, load: ArrayLike) -> FloatArray:
        """M⁻¹ (Q − f(q, q̇)): the acceleration eq. (28) gives at (q, q̇) under the load Q.

        HHT-α's own acceleration a_n approximates q̈(t_n + αΔt), so it is only first-order accurate
        as q̈(t_n) when α < 0; this is second order wherever q and q̇ are.
        """
        return np.linalg.solve(
            self._mass, np.asarray(load, dtype=float).reshape(self.n_dof) - self.internal_force(q, v)
        )

    def internal_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        raise NotImplementedError

    def tangent(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        raise NotImplementedError

    def strain_energy(self, q: FloatArray) -> float:
        raise NotImplementedError

    def damping_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        raise NotImplementedError


class LinearModel(StructuralModel):
    """M·q̈ + C·q̇ + K·q = Q: eq. (28) with f(q, q̇) = C·q̇ + K·q.

    Parameters
    ----------
    M : array_like, (n, n)
        Mass matrix, symmetric positive definite.
    C : array_like, (n, n)
        Damping matrix, symmetric positive semi-definite.
    K : array_like, (n, n)
        Stiffness matrix, symmetric positive semi-definite (a free rigid-body mode is allowed).
    """

    def __init__(self, M: ArrayLike, C: ArrayLike, K: ArrayLike) -> None:
        super().__init__(M)
        n = self.n_dof
        damping = symmetric_matrix("C (damping matrix)", square_matrix("C (damping matrix)", C, n))
        stiffness = symmetric_matrix("K (stiffness matrix)", square_matrix("K (stiffness matrix)", K, n))
        self._damping = _read_only(definite_matrix("C (damping matrix)", damping, strict=False))
        self._stiffness = _read_only(definite_matrix("K (stiffness matrix)", stiffness, strict=False))

    @property
    def damping_matrix(self) -> FloatArray:
        return self._damping

    @property
    def stiffness_matrix(self) -> FloatArray:
        return self._stiffness

    def internal_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        return self._damping @ v + self._stiffness @ q

    def tangent(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        return self._stiffness, self._damping

    def strain_energy(self, q: FloatArray) -> float:
        return 0.5 * float(q @ self._stiffness @ q)

    def damping_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        return self._damping @ v

    def natural_frequencies(self) -> FloatArray:
        """Undamped natural angular frequencies ω_i [rad/s] (K φ = ω² M φ), ascending."""
        from scipy.linalg import eigh

        squared = eigh(self._stiffness, self._mass, eigvals_only=True)
        return np.sqrt(np.clip(squared, 0.0, None))


def piston_model(mass: float, damping: float, stiffness: float) -> LinearModel:
    """The paper's elastically supported piston (§5): one DOF, m·q̈ + c·q̇ + k·q = Q.

    The paper uses m = 0.5 kg, c = 0.01 kg/s, k = 1e5 N/m.

    Parameters
    ----------
    mass : float
        m [kg], > 0.
    damping : float
        c [kg/s], >= 0.
    stiffness : float
        k [N/m], >= 0.
    """
    m = positive_scalar("mass", mass)
    c = non_negative_scalar("damping", damping)
    k = non_negative_scalar("stiffness", stiffness)
    return LinearModel([[m]], [[c]], [[k]])


class CubicSpringModel(StructuralModel):
    """One DOF with a cubic spring: m·q̈ + c·q̇ + k1·q + k3·q³ = Q.

    k3 > 0 hardens the spring, k3 < 0 softens it (the restoring force then peaks at
    q = ±sqrt(k1 / (3|k3|)) and the tangent stiffness becomes negative beyond).

    Parameters
    ----------
    mass : float
        m [kg], > 0.
    damping : float
        c [kg/s], >= 0.
    stiffness : float
        k1 [N/m], >= 0.
    stiffness_cubic : float
        k3 [N/m³], any sign.
    """

    def __init__(self, mass: float, damping: float, stiffness: float, stiffness_cubic: float) -> None:
        super().__init__([[positive_scalar("mass", mass)]])
        self.damping = non_negative_scalar("damping", damping)
        self.stiffness = non_negative_scalar("stiffness", stiffness)
        self.stiffness_cubic = real_scalar("stiffness_cubic", stiffness_cubic)

    def internal_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        return self.damping * v + (self.stiffness + self.stiffness_cubic * q * q) * q

    def tangent(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        k_t = (self.stiffness + 3.0 * self.stiffness_cubic * q * q).reshape(1, 1)
        return k_t, np.array([[self.damping]])

    def strain_energy(self, q: FloatArray) -> float:
        x = float(q[0])
        return 0.5 * self.stiffness * x * x + 0.25 * self.stiffness_cubic * x**4

    def evaluate_one_dof(self, q: float, v: float) -> tuple[float, float, float, float]:
        """f, ∂f/∂q, ∂f/∂q̇ and the damping force at floats q, v."""
        damping_force = self.damping * v
        return (
            (self.stiffness + self.stiffness_cubic * q * q) * q + damping_force,
            self.stiffness + 3.0 * self.stiffness_cubic * q * q,
            self.damping,
            damping_force,
        )

    def damping_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        return self.damping * v


# Gauss-Legendre on [0, 1]: the line integral of a polynomial restoring force of degree <= 15 is exact.
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GAUSS_NODES = 0.5 * (_GAUSS_NODES + 1.0)
_GAUSS_WEIGHTS = 0.5 * _GAUSS_WEIGHTS


class CallableModel(StructuralModel):
    """A model given by user functions: f(q, q̇) and its tangent.

    Parameters
    ----------
    M : array_like, (n, n)
        Mass matrix, symmetric positive definite.
    force : callable
        ``force(q, v) -> f`` with q, v and f arrays of shape (n,).
    tangent : callable
        ``tangent(q, v) -> (K_t, C_t)``, the Jacobians ∂f/∂q and ∂f/∂q̇, each (n, n). Newton's
        method converges quadratically only if this is the true Jacobian (see ``tangent_error``).
    potential : callable, optional
        ``potential(q) -> U`` with ``∂U/∂q = f(q, 0)`` and U(0) = 0. Without it, the strain energy
        is the line integral of f(s·q, 0)·q over s ∈ [0, 1] (8-point Gauss-Legendre), valid for a
        conservative restoring force.
    damping_force : callable, optional
        ``damping_force(q, v)``, the dissipative part of f. Without it, f(q, v) − f(q, 0), which is
        right whenever f splits into a restoring and a velocity-dependent part.

    The functions are called once at q = v = 0 on construction to check their shapes.
    """

    def __init__(
        self,
        M: ArrayLike,
        force: Callable[[FloatArray, FloatArray], ArrayLike],
        tangent: Callable[[FloatArray, FloatArray], tuple[ArrayLike, ArrayLike]],
        potential: Callable[[FloatArray], SupportsFloat] | None = None,
        damping_force: Callable[[FloatArray, FloatArray], ArrayLike] | None = None,
    ) -> None:
        super().__init__(M)
        for name, function in (
            ("force", force),
            ("tangent", tangent),
            ("potential", potential),
            ("damping_force", damping_force),
        ):
            if function is not None and not callable(function):
                raise StructureInputError(name, repr(function), "must be a callable")
        self._force, self._tangent = force, tangent
        self._potential, self._damping_force = potential, damping_force
        zero = np.zeros(self.n_dof)
        self._check_shape("force(q, v)", self.internal_force(zero, zero), (self.n_dof,))
        stiffness, damping = self.tangent(zero, zero)
        self._check_shape("tangent(q, v)[0] (K_t)", stiffness, (self.n_dof, self.n_dof))
        self._check_shape("tangent(q, v)[1] (C_t)", damping, (self.n_dof, self.n_dof))

    @staticmethod
    def _check_shape(name: str, value: FloatArray, shape: tuple[int, ...]) -> None:
        if value.shape != shape:
            raise StructureInputError(name, f"an array of shape {value.shape}", f"must have shape {shape}")

    def internal_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        return np.asarray(self._force(q, v), dtype=float)

    def tangent(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        stiffness, damping = self._tangent(q, v)
        return np.asarray(stiffness, dtype=float), np.asarray(damping, dtype=float)

    def strain_energy(self, q: FloatArray) -> float:
        if self._potential is not None:
            return float(self._potential(q))
        zero = np.zeros_like(q)
        return float(sum(w * (self.internal_force(s * q, zero) @ q) for s, w in zip(_GAUSS_NODES, _GAUSS_WEIGHTS)))

    def damping_force(self, q: FloatArray, v: FloatArray) -> FloatArray:
        if self._damping_force is not None:
            return np.asarray(self._damping_force(q, v), dtype=float)
        return self.internal_force(q, v) - self.internal_force(q, np.zeros_like(v))


def tangent_error(model: StructuralModel, q: ArrayLike, v: ArrayLike, relative_step: float = 1e-6) -> float:
    """Largest relative difference between ``model.tangent`` and central finite differences of f.

    Parameters
    ----------
    model : StructuralModel
    q, v : array_like
        Where to compare.
    relative_step : float
        Finite-difference step relative to max(1, |q|) (resp. |v|).

    Returns
    -------
    float
        max |J_model − J_fd| / max(|J_fd|, tiny) over both Jacobians. Finite differences carry an
        error of about eps·|f| / step, so a correct tangent gives ≲ 1e-5 even where one Jacobian
        (a light damper next to a stiff spring) is tiny compared with |f|; a wrong one gives O(0.1–1).
    """
    q_array, v_array = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    stiffness, damping = model.tangent(q_array, v_array)
    worst = 0.0
    for analytic, point, index in ((stiffness, q_array, 0), (damping, v_array, 1)):
        h = relative_step * max(1.0, float(np.max(np.abs(point))))
        numeric = np.empty_like(analytic)
        for j in range(point.shape[0]):
            step = np.zeros_like(point)
            step[j] = h
            args_plus, args_minus = [q_array, v_array], [q_array, v_array]
            args_plus[index] = point + step
            args_minus[index] = point - step
            numeric[:, j] = (model.internal_force(*args_plus) - model.internal_force(*args_minus)) / (2 * h)
        scale = max(float(np.max(np.abs(numeric))), np.finfo(float).tiny)
        worst = max(worst, float(np.max(np.abs(analytic - numeric))) / scale)
    return worst


# Models an adapter can build from scalar parameters alone (the FMU's and the scenario files').
MODELS: dict[str, Callable[..., StructuralModel]] = {
    "piston": piston_model,
    "cubic_spring": CubicSpringModel,
}


def build_model(name: str, **parameters: float) -> StructuralModel:
    """Build a registered model by name, e.g. ``build_model("piston", mass=0.5, damping=0.01, stiffness=1e5)``.

    Raises
    ------
    StructureInputError
        For an unknown name, an unknown or missing parameter, or a bad value.
    """
    if name not in MODELS:
        raise StructureInputError("model", repr(name), f"must be one of {sorted(MODELS)}")
    factory = MODELS[name]
    accepted = list(inspect.signature(factory).parameters)
    unknown = sorted(set(parameters) - set(accepted))
    if unknown:
        raise StructureInputError(f"{name} parameter(s)", unknown, f"accepted parameters are {accepted}")
    missing = [p for p in accepted if p not in parameters]
    if missing:
        raise StructureInputError(f"{name} parameter(s)", f"missing {missing}", f"all of {accepted} are required")
    return factory(**parameters)


def model_parameters(name: str) -> tuple[str, ...]:
    """Names of the parameters the registered model ``name`` takes."""
    if name not in MODELS:
        raise StructureInputError("model", repr(name), f"must be one of {sorted(MODELS)}")
    return tuple(inspect.signature(MODELS[name]).parameters)
