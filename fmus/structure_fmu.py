"""``fsi_structure``: the HHT-α structure of :mod:`structure` as an FMI 2.0 co-simulation FMU.

A thin adapter (no physics here): parameters build a :mod:`structure` model and
:class:`structure.HHTStepper`; ``doStep`` calls :meth:`HHTStepper.advance`, which integrates
eq. (28), m q̈ + c q̇ + k q + k3 q³ = Q, with HHT-α in equal sub-steps no longer than ``max_step``.

Input timing (the contract with the master)
-------------------------------------------
``force_interpolation = "linear"`` (default): the force set before ``doStep(t_n, h)`` is the load
at the *end* of the step, Q(t_n + h); the load at the start, Q(t_n), is the force that was set
before the previous ``doStep`` (for the first step: the value at ``fmi2ExitInitializationMode``,
which also gives a0 from equilibrium).  The load is linear in t in between.  This is a linear
(first-order) hold on the master's samples, delayed by nothing, and what an implicit or a
predictor-based master needs.  With a conventional serial staggered master that sets the force of
t_n before stepping from t_n, it acts as a delay of one step.

``force_interpolation = "hold"``: the FMI default: the force set before ``doStep`` acts unchanged
over the whole step.

Outputs are valid from fmi2EnterInitializationMode on: read in initialization mode they are the
initial state from the parameters and the force set so far (a0 from equilibrium).  Outputs at a
communication point are the state there; none depends directly on an input set at
that point (``dependencies=""``).  The state saved by fmi2GetFMUstate is complete: the immutable
:class:`structure.StructureState` (t, q, v, a, works), the start-of-step force, the stepper and every
variable's value, so restore-and-repeat is bit-identical.

A Newton failure (nonlinear spring) makes ``doStep`` return fmi2Discard with the state unchanged
at t_n, after a warning naming the step; invalid parameters or inputs return fmi2Error.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Status

from fmus.adapter_support import (
    OutputsInInitialization,
    check_parameters,
    fmi_call,
    register_interface,
    reject,
)
from fmus.specs import STRUCTURE
from structure import (
    CubicSpringModel,
    HHTStepper,
    NewtonConvergenceError,
    StructuralModel,
    StructureState,
    kinetic_energy,
    piston_model,
    strain_energy,
)

#: Relative tolerance on currentCommunicationPoint against the FMU's own time.
TIME_TOLERANCE = 1e-9


class FsiStructure(OutputsInInitialization, Fmi2Slave):
    """FMI 2.0 co-simulation slave of :mod:`structure` (interface: :data:`fmus.specs.STRUCTURE`)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.modelName = STRUCTURE.name
        self.description = STRUCTURE.description
        register_interface(self, STRUCTURE)
        self._start_time = 0.0
        self._model: StructuralModel | None = None
        self._stepper: HHTStepper | None = None
        self._state: StructureState | None = None
        self._force_start = 0.0

    @fmi_call()
    def setup_experiment(
        self, start_time: float, stop_time: float | None = None, tolerance: float | None = None
    ) -> None:
        self._start_time = float(start_time)

    @fmi_call()
    def initial_outputs(self) -> None:
        """The state at the start time from the parameters and the force set so far."""
        self._initial_state("fmi2GetReal in initialization mode")

    @fmi_call()
    def exit_initialization_mode(self) -> None:
        self._initializing = False
        self._initial_state("fmi2ExitInitializationMode")

    def _initial_state(self, call: str) -> None:
        check_parameters(self, STRUCTURE, call)
        model: StructuralModel
        if self.stiffness_cubic == 0.0:
            model = piston_model(self.mass, self.damping, self.stiffness)  # linear: no Newton
        else:
            model = CubicSpringModel(self.mass, self.damping, self.stiffness, self.stiffness_cubic)
        self._model = model
        self._stepper = stepper = HHTStepper(
            model, alpha=self.alpha, newton_tol=self.newton_tol, newton_max_iter=self.newton_max_iter
        )
        force = self._checked_force(call)
        self._state = stepper.initial_state(self._start_time, self.x0, self.v0, force)
        self._force_start = force
        self._publish(force)

    @fmi_call(failed=False)
    def do_step(self, current_time: float, step_size: float) -> bool:
        state, stepper = self._state, self._stepper
        if state is None or stepper is None or self._initializing:
            reject(self, f"{STRUCTURE.name}: fmi2DoStep before fmi2ExitInitializationMode")
        if not (step_size > 0.0 and math.isfinite(step_size)):
            reject(
                self,
                f"{STRUCTURE.name}: fmi2DoStep: communicationStepSize = {step_size!r} is not allowed: "
                "allowed values are > 0 and finite",
            )
        if abs(current_time - state.t) > TIME_TOLERANCE * max(abs(state.t), step_size):
            reject(
                self,
                f"{STRUCTURE.name}: fmi2DoStep: currentCommunicationPoint = {current_time!r} is not "
                f"allowed: the FMU is at t = {state.t!r}; restore a saved state (fmi2SetFMUstate) "
                "to step from another time",
            )
        force_end = self._checked_force("fmi2DoStep")
        force_start = self._force_start if self.force_interpolation == "linear" else force_end
        try:
            new_state = stepper.advance(state, current_time + step_size, force_start, force_end, self.max_step)
        except NewtonConvergenceError as exc:
            self.log(str(exc).replace("%", "%%"), Fmi2Status.warning, "logStatusWarning")
            return False  # fmi2Discard: the state stays at t_n
        self._state = new_state
        self._force_start = force_end
        self._publish(force_end)
        return True

    def _checked_force(self, where: str) -> float:
        force = float(self.force)
        if not math.isfinite(force):
            reject(
                self, f"{STRUCTURE.name}: {where}: input force = {force!r} is not allowed: allowed values are finite"
            )
        return force

    def _publish(self, load: float) -> None:
        state, model = self._state, self._model
        assert state is not None and model is not None, "the outputs are published from the initial state on"
        self.displacement = float(state.q[0])
        self.velocity = float(state.v[0])
        # HHT's own a_n approximates q̈(t_n + αΔt): first order as q̈(t_n) for α < 0.  Eq. (28)
        # at (q_n, q̇_n) under the load of t_n is second order, which the master's predictors need.
        self.acceleration = float(model.equilibrium_acceleration(state.q, state.v, load)[0])
        self.kinetic_energy = kinetic_energy(model, state)
        self.strain_energy = float(strain_energy(model, state))
        self.damping_work = float(state.damping_work)

    # Complete state: solver objects are immutable values or pure caches, so references suffice.
    @fmi_call()
    def _get_fmu_state(self) -> dict[str, Any]:
        return {
            "variables": {v.name: getattr(self, v.name) for v in STRUCTURE.variables},
            "internal": (self._start_time, self._model, self._stepper, self._state, self._force_start),
        }

    @fmi_call()
    def _set_fmu_state(self, state: Mapping[str, Any]) -> None:
        for name, value in state["variables"].items():
            setattr(self, name, value)
        self._start_time, self._model, self._stepper, self._state, self._force_start = state["internal"]
