"""HHT-α time integration of eq. (28), m·q̈ + f(q, q̇) = Q (Hilber, Hughes & Taylor 1977).

The paper (§4, "Advance in time of the structural model") integrates eq. (28) with the HHT method.
This is the original HHT form, with α applied to every force term and the inertia at t_{n+1}:

    M a_{n+1} + (1+α) f(q_{n+1}, v_{n+1}) − α f(q_n, v_n) = (1+α) Q_{n+1} − α Q_n,
    q_{n+1} = q_n + Δt v_n + Δt² [(1/2 − β) a_n + β a_{n+1}],
    v_{n+1} = v_n + Δt [(1 − γ) a_n + γ a_{n+1}],

with α ∈ [−1/3, 0], β = (1 − α)²/4, γ = (1 − 2α)/2 (α = 0 is the trapezoidal rule). For linear
f = C v + K q this is HHT's algorithm with the load weighted like the other forces (the form of
Hughes 1987, §9.3; it equals HHT's Q(t_{n+1+α}) whenever Q is linear over the step). For nonlinear
f the force values are weighted, not their arguments: the usual "HHT on the internal force"
variant. Second order in q and q̇; a_{n+1} is second order as q̈(t_{n+1} + αΔt) but only first
order as q̈(t_{n+1}) when α < 0 (``StructuralModel.equilibrium_acceleration`` is second order).

Linear models: the step is an affine map of (q_n, v_n, a_n, Q_n, Q_{n+1}), precomputed once per step
size from one Cholesky factorisation of M + (1+α)(γΔt C + βΔt² K) and cached. Nonlinear models:
Newton's method on the residual above, unknown a_{n+1}, iteration matrix
M + (1+α)(γΔt C_t + βΔt² K_t) from the model's tangent.
"""

import math
from collections import OrderedDict
from typing import Callable, Sequence, cast

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from .arrays import ArrayLike, FloatArray, Load
from .errors import NewtonConvergenceError, StructureInputError
from .models import LinearModel, StructuralModel
from .state import StructureState
from .validation import positive_int, positive_scalar, real_scalar, real_vector

ALPHA_MIN, ALPHA_MAX = -1.0 / 3.0, 0.0
# Round-off in t_end − t must not add a sub-step: a duration within a relative 1e-12 of k·max_step
# is taken in k sub-steps (each then exceeds max_step by at most that fraction).
SUBSTEP_SLACK = 1e-12
# Distinct step sizes whose linear propagators are kept. A master at a fixed communication step
# sees only a few distinct float values of t_end − t, so a small cache hits almost always.
PROPAGATOR_CACHE_SIZE = 32
_TINY = float(np.finfo(float).tiny)

# (relative, absolute) residual of each Newton iterate, collected when a report is asked for
Trace = list[tuple[float, float]]
# One step on the stacked state [q, v, a] and the two works: (x, load_work, damping_work, t, dt,
# load_n, load_np1, trace) -> (x, load_work, damping_work). The one-DOF steps take float loads, the
# others arrays; ``HHTStepper._load`` gives each the kind it takes, so the arguments stay open here.
StepArrays = Callable[..., tuple[FloatArray, float, float]]


def hht_coefficients(alpha: float) -> tuple[float, float, float]:
    """β = (1 − α)²/4 and γ = (1 − 2α)/2 for α ∈ [−1/3, 0] (second order, unconditionally stable)."""
    alpha = real_scalar("alpha", alpha)
    if not ALPHA_MIN <= alpha <= ALPHA_MAX:
        raise StructureInputError(
            "alpha",
            alpha,
            "must lie in [-1/3, 0]: HHT-α is second-order accurate and unconditionally stable only there",
        )
    return alpha, (1.0 - alpha) ** 2 / 4.0, (1.0 - 2.0 * alpha) / 2.0


class NewtonReport:
    """How a step's equations were solved.

    Attributes
    ----------
    iterations : int
        Newton updates performed (0 for a linear model, solved directly).
    residuals : tuple of float
        Relative residual ‖R‖∞ / (force scale) before each update and after the last one.
    residual_norms : tuple of float
        The same residuals in force units, ‖R‖∞ [N].
    """

    __slots__ = ("iterations", "residuals", "residual_norms")
    iterations: int
    residuals: tuple[float, ...]
    residual_norms: tuple[float, ...]

    def __init__(self, trace: Sequence[tuple[float, float]]) -> None:
        self.residuals = tuple(relative for relative, _ in trace)
        self.residual_norms = tuple(absolute for _, absolute in trace)
        self.iterations = max(len(trace) - 1, 0)

    def __repr__(self) -> str:
        return f"NewtonReport(iterations={self.iterations}, residuals={self.residuals})"


class HHTStepper:
    """HHT-α integrator for a structural model (state-explicit: it holds no solution state).

    Parameters
    ----------
    model : StructuralModel
        ``LinearModel``/``piston_model`` (solved directly) or a nonlinear model (Newton).
    alpha : float
        HHT parameter in [−1/3, 0]; 0 is the trapezoidal rule (no numerical dissipation), −1/3
        gives the strongest high-frequency damping, spectral radius (1+α)/(1−α) as ωΔt → ∞.
    newton_tol : float
        Relative residual ‖R‖∞ / (largest force term of the step) at which Newton stops, > 0.
    newton_max_iter : int
        Newton updates allowed per step, >= 1.

    Notes
    -----
    The stepper caches, for linear models, the step propagator per step size; that cache is a pure
    function of the step size, so results never depend on the history of calls (a replay after a
    rollback is bit-identical).
    """

    def __init__(
        self, model: StructuralModel, alpha: float = 0.0, newton_tol: float = 1e-10, newton_max_iter: int = 25
    ) -> None:
        if not isinstance(model, StructuralModel):
            raise StructureInputError(
                "model", repr(model), "must be a StructuralModel (LinearModel, CubicSpringModel, CallableModel, ...)"
            )
        self.model = model
        self.alpha, self.beta, self.gamma = hht_coefficients(alpha)
        self.newton_tol = positive_scalar("newton_tol", newton_tol)
        self.newton_max_iter = positive_int("newton_max_iter", newton_max_iter)
        self._n = model.n_dof
        self._mass = model.mass_matrix
        self._propagators: OrderedDict[float, FloatArray] = OrderedDict()
        self._step_arrays: StepArrays
        if isinstance(model, LinearModel):
            self._damping, self._stiffness = model.damping_matrix, model.stiffness_matrix
            self._step_arrays = self._linear_step_one_dof if self._n == 1 else self._linear_step
        elif self._n == 1 and model.evaluate_one_dof is not None:
            self._evaluate_one_dof = model.evaluate_one_dof
            self._mass_one_dof = float(self._mass[0, 0])
            self._step_arrays = self._newton_step_one_dof
        else:
            self._step_arrays = self._newton_step

    # ------------------------------------------------------------------ public API

    def initial_state(self, t0: float, q0: ArrayLike, v0: ArrayLike, load0: ArrayLike) -> StructureState:
        """The state at t0 with the acceleration from equilibrium, a0 = M⁻¹ (Q(t0) − f(q0, v0)).

        Parameters
        ----------
        t0 : float
            Start time [s].
        q0, v0, load0 : array_like
            Displacement, velocity and load Q at t0 (scalars accepted for one DOF).
        """
        n = self._n
        q = real_vector("q0", q0, n)
        v = real_vector("v0", v0, n)
        load = real_vector("load0", load0, n)
        a = np.linalg.solve(self._mass, load - self.model.internal_force(q, v))
        return StructureState(t0, q, v, a)

    def step(self, state: StructureState, dt: float, load_n: ArrayLike, load_np1: ArrayLike) -> StructureState:
        """One HHT-α step of size dt with the loads Q(t_n) and Q(t_n + dt); returns the new state."""
        dt, load_n, load_np1 = self._step_arguments(state, dt, load_n, load_np1)
        x, load_work, damping_work = self._step_arrays(
            state._x, state._load_work, state._damping_work, state.t, dt, load_n, load_np1, None
        )
        return StructureState._from_stacked(state.t + dt, x, self._n, load_work, damping_work)

    def step_with_report(
        self, state: StructureState, dt: float, load_n: ArrayLike, load_np1: ArrayLike
    ) -> tuple[StructureState, NewtonReport]:
        """Like ``step``, and also return a ``NewtonReport`` with the residual history (empty for a linear model)."""
        dt, load_n, load_np1 = self._step_arguments(state, dt, load_n, load_np1)
        trace: Trace = []
        x, load_work, damping_work = self._step_arrays(
            state._x, state._load_work, state._damping_work, state.t, dt, load_n, load_np1, trace
        )
        new_state = StructureState._from_stacked(state.t + dt, x, self._n, load_work, damping_work)
        return new_state, NewtonReport(trace)

    def advance(
        self, state: StructureState, t_end: float, load_start: ArrayLike, load_end: ArrayLike, max_step: float
    ) -> StructureState:
        """Integrate from ``state.t`` to exactly ``t_end`` in equal sub-steps no longer than ``max_step``.

        The load is linear in time between ``load_start`` (at ``state.t``) and ``load_end`` (at
        ``t_end``), as over one coupling step: it takes ceil((t_end − t) / max_step) sub-steps, the
        load of each sub-step end interpolated. ``t_end == state.t`` returns ``state`` itself.
        """
        self._check_state(state)
        end = real_scalar("t_end", t_end)
        duration = end - state.t
        if duration < 0.0:
            raise StructureInputError("t_end", end, f"must be >= the state's time t = {state.t!r}")
        step_limit = positive_scalar("max_step", max_step)
        first, last = self._load("load_start", load_start), self._load("load_end", load_end)
        if duration == 0.0:
            return state
        substeps = max(1, math.ceil(duration / step_limit * (1.0 - SUBSTEP_SLACK)))
        dt = duration / substeps
        x, load_work, damping_work = state._x, state._load_work, state._damping_work
        load_before = first
        for j in range(substeps):
            load_after = last if j == substeps - 1 else first + ((j + 1) / substeps) * (last - first)
            x, load_work, damping_work = self._step_arrays(
                x, load_work, damping_work, state.t + j * dt, dt, load_before, load_after, None
            )
            load_before = load_after
        return StructureState._from_stacked(end, x, self._n, load_work, damping_work)

    # ------------------------------------------------------------------ argument handling

    def _load(self, name: str, value: object) -> Load:
        # Hot path (once per FMU communication step): one DOF's load is carried as a plain float.
        if self._n == 1 and type(value) is float:
            if not math.isfinite(value):
                raise StructureInputError(name, value, "must be finite")
            return value
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise StructureInputError(name, repr(value), f"must be {self._n} real number(s)") from None
        if self._n == 1 and array.size == 1 and array.ndim <= 1:
            return self._load(name, float(array.reshape(1)[0]))
        if array.shape != (self._n,):
            raise StructureInputError(
                name, f"an array of shape {array.shape}", f"must have shape ({self._n},) to match the model"
            )
        if not np.isfinite(array).all():
            raise StructureInputError(name, array.tolist(), "must be finite")
        return array

    def _check_state(self, state: object) -> None:
        if not isinstance(state, StructureState) or state.n_dof != self._n:
            raise StructureInputError("state", repr(state), f"must be a StructureState with {self._n} DOF(s)")

    def _step_arguments(
        self, state: StructureState, dt: float, load_n: ArrayLike, load_np1: ArrayLike
    ) -> tuple[float, Load, Load]:
        self._check_state(state)
        return positive_scalar("dt", dt), self._load("load_n", load_n), self._load("load_np1", load_np1)

    # ------------------------------------------------------------------ linear models

    def _extended_propagator(self, dt: float) -> FloatArray:
        # Cached per exact step size: the cache is a pure function of dt, never of call history.
        propagator = self._propagators.get(dt)
        if propagator is None:
            propagator = self._build_propagator(dt)
            self._propagators[dt] = propagator
            if len(self._propagators) > PROPAGATOR_CACHE_SIZE:
                self._propagators.popitem(last=False)
        else:
            self._propagators.move_to_end(dt)
        return propagator

    def _build_propagator(self, dt: float) -> FloatArray:
        """Rows: [q, v, a]_{n+1}, Δq, (Q_n + Q_{n+1})/2, C (v_n + v_{n+1})/2, acting on [q, v, a, Q_n, Q_{n+1}]_n.

        One matrix-vector product then gives the new state and both trapezoidal works.
        """
        n, alpha, beta, gamma = self._n, self.alpha, self.beta, self.gamma
        M, C, K = self._mass, self._damping, self._stiffness
        eye, zero = np.eye(n), np.zeros((n, n))
        # Predictors and the right-hand side as matrices acting on [q_n, v_n, a_n, Q_n, Q_{n+1}].
        q_old = np.hstack((eye, zero, zero, zero, zero))
        v_old = np.hstack((zero, eye, zero, zero, zero))
        q_pred = np.hstack((eye, dt * eye, (0.5 - beta) * dt * dt * eye, zero, zero))
        v_pred = np.hstack((zero, eye, (1.0 - gamma) * dt * eye, zero, zero))
        load_n = np.hstack((zero, zero, zero, eye, zero))
        load_np1 = np.hstack((zero, zero, zero, zero, eye))
        rhs = (
            (1.0 + alpha) * load_np1
            - alpha * load_n
            + alpha * (K @ q_old + C @ v_old)
            - (1.0 + alpha) * (C @ v_pred + K @ q_pred)
        )
        effective = M + (1.0 + alpha) * (gamma * dt * C + beta * dt * dt * K)
        a_new = cho_solve(cho_factor(effective), rhs)
        q_new = q_pred + beta * dt * dt * a_new
        v_new = v_pred + gamma * dt * a_new
        return np.ascontiguousarray(
            np.vstack((q_new, v_new, a_new, q_new - q_old, 0.5 * (load_n + load_np1), 0.5 * C @ (v_old + v_new)))
        )

    def _linear_step(
        self,
        x: FloatArray,
        load_work: float,
        damping_work: float,
        t: float,
        dt: float,
        load_n: FloatArray,
        load_np1: FloatArray,
        trace: Trace | None,
    ) -> tuple[FloatArray, float, float]:
        n = self._n
        z = np.empty(5 * n)
        z[: 3 * n] = x
        z[3 * n : 4 * n] = load_n
        z[4 * n :] = load_np1
        w = self._extended_propagator(dt) @ z
        dq = w[3 * n : 4 * n]
        # Trapezoidal works over the step: for α = 0 they close the discrete energy balance exactly.
        return w[: 3 * n], load_work + float(dq @ w[4 * n : 5 * n]), damping_work + float(dq @ w[5 * n :])

    def _linear_step_one_dof(
        self,
        x: FloatArray,
        load_work: float,
        damping_work: float,
        t: float,
        dt: float,
        load_n: float,
        load_np1: float,
        trace: Trace | None,
    ) -> tuple[FloatArray, float, float]:
        # The same product as _linear_step with Python floats around it: about 2 µs less per step,
        # which matters at one call per communication step (see docs/explanation/structure.md).
        q, v, a = x.tolist()
        w = self._extended_propagator(dt) @ np.array((q, v, a, load_n, load_np1))
        _, _, _, dq, mean_load, mean_damping_force = w.tolist()
        return w[:3], load_work + dq * mean_load, damping_work + dq * mean_damping_force

    # ------------------------------------------------------------------ nonlinear models

    def _newton_converged(
        self, relative: float, absolute: float, trace: Trace | None, t: float, dt: float, iteration: int
    ) -> bool:
        """The convergence test of both Newton loops: True when converged; raises on a non-finite
        residual or when the iteration limit is reached unconverged."""
        if trace is not None:
            trace.append((relative, absolute))
        if not math.isfinite(relative):
            raise NewtonConvergenceError(t, dt, relative, self.newton_tol, iteration, "non-finite residual")
        if relative <= self.newton_tol:
            return True
        if iteration == self.newton_max_iter:
            raise NewtonConvergenceError(
                t, dt, relative, self.newton_tol, iteration, "iteration limit newton_max_iter reached"
            )
        return False

    def _newton_step(
        self,
        x0: FloatArray,
        load_work: float,
        damping_work: float,
        t: float,
        dt: float,
        load_n: Load,
        load_np1: Load,
        trace: Trace | None,
    ) -> tuple[FloatArray, float, float]:
        n, alpha, beta, gamma = self._n, self.alpha, self.beta, self.gamma
        model, M = self.model, self._mass
        q0, v0, a0 = x0[:n], x0[n : 2 * n], x0[2 * n :]
        dq_da, dv_da = beta * dt * dt, gamma * dt
        q_pred = q0 + dt * v0 + (0.5 - beta) * dt * dt * a0
        v_pred = v0 + (1.0 - gamma) * dt * a0
        load_n = np.asarray(load_n, dtype=float).reshape(n)
        load_np1 = np.asarray(load_np1, dtype=float).reshape(n)
        f0 = model.internal_force(q0, v0)
        weighted_old = alpha * f0
        weighted_load = (1.0 + alpha) * load_np1 - alpha * load_n
        fixed = weighted_old + weighted_load
        fixed_scale = max(_max_abs(weighted_old), (1.0 + alpha) * _max_abs(load_np1), -alpha * _max_abs(load_n))
        a = a0.copy()
        q = q_pred + dq_da * a
        v = v_pred + dv_da * a
        for iteration in range(self.newton_max_iter + 1):
            f = model.internal_force(q, v)
            inertia = M @ a
            residual = inertia + (1.0 + alpha) * f - fixed
            scale = max(fixed_scale, _max_abs(inertia), (1.0 + alpha) * _max_abs(f), _TINY)
            absolute = _max_abs(residual)
            relative = absolute / scale
            if self._newton_converged(relative, absolute, trace, t, dt, iteration):
                break
            stiffness, damping = model.tangent(q, v)
            iteration_matrix = M + (1.0 + alpha) * (dq_da * stiffness + dv_da * damping)
            try:
                da = -_solve(iteration_matrix, residual)
            except np.linalg.LinAlgError:
                raise NewtonConvergenceError(
                    t, dt, relative, self.newton_tol, iteration, "singular iteration matrix"
                ) from None
            a = a + da
            q = q + dq_da * da
            v = v + dv_da * da
        dq = q - q0
        dissipative = model.damping_force(q0, v0) + model.damping_force(q, v)
        load_work += 0.5 * float(dq @ (load_n + load_np1))
        damping_work += 0.5 * float(dq @ dissipative)
        return np.concatenate((q, v, a)), load_work, damping_work

    def _newton_step_one_dof(
        self,
        x0: FloatArray,
        load_work: float,
        damping_work: float,
        t: float,
        dt: float,
        load_n: float,
        load_np1: float,
        trace: Trace | None,
    ) -> tuple[FloatArray, float, float]:
        # _newton_step in Python floats for one DOF: same iteration, same scale, same errors.
        alpha, beta, gamma = self.alpha, self.beta, self.gamma
        evaluate, m = self._evaluate_one_dof, self._mass_one_dof
        q0, v0, a0 = x0.tolist()
        dq_da, dv_da = beta * dt * dt, gamma * dt
        q_pred = q0 + dt * v0 + (0.5 - beta) * dt * dt * a0
        v_pred = v0 + (1.0 - gamma) * dt * a0
        f0, _, _, damping0 = evaluate(q0, v0)
        weighted_old = alpha * f0
        fixed = weighted_old + (1.0 + alpha) * load_np1 - alpha * load_n
        fixed_scale = max(abs(weighted_old), (1.0 + alpha) * abs(load_np1), -alpha * abs(load_n))
        a = a0
        q = q_pred + dq_da * a
        v = v_pred + dv_da * a
        for iteration in range(self.newton_max_iter + 1):
            f, stiffness, damping, damping1 = evaluate(q, v)
            inertia = m * a
            residual = inertia + (1.0 + alpha) * f - fixed
            absolute = abs(residual)
            relative = absolute / max(fixed_scale, abs(inertia), (1.0 + alpha) * abs(f), _TINY)
            if self._newton_converged(relative, absolute, trace, t, dt, iteration):
                break
            pivot = m + (1.0 + alpha) * (dq_da * stiffness + dv_da * damping)
            if pivot == 0.0 or not math.isfinite(pivot):
                raise NewtonConvergenceError(t, dt, relative, self.newton_tol, iteration, "singular iteration matrix")
            da = -residual / pivot
            a += da
            q += dq_da * da
            v += dv_da * da
        dq = q - q0
        load_work += 0.5 * dq * (load_n + load_np1)
        damping_work += 0.5 * dq * (damping0 + damping1)
        return np.array((q, v, a)), load_work, damping_work


def _max_abs(array: FloatArray) -> float:
    return float(np.abs(array).max())


def _solve(matrix: FloatArray, rhs: FloatArray) -> FloatArray:
    if matrix.shape[0] == 1:
        pivot = float(matrix[0, 0])
        if pivot == 0.0 or not math.isfinite(pivot):
            raise np.linalg.LinAlgError("zero pivot")
        return rhs / pivot
    # float64 in, float64 out; numpy's annotations promise only "some float"
    return cast(FloatArray, np.linalg.solve(matrix, rhs))
