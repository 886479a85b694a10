"""What the pythonfmu adapters share: registering variables from a spec, and fmi2 statuses.

No exception may reach pythonfmu 0.7: it reports fmi2Fatal and double-releases the Python
instance (a later crash).  Every FMI entry point of an adapter is wrapped by :func:`fmi_call`:

- :func:`reject` (or a ``ValueError`` from the solvers, whose messages name the value and what is
  allowed) logs the reason at fmi2Error and ends the call;
- any other exception (``KeyboardInterrupt`` included) is logged with its traceback at fmi2Fatal
  and ends the call;

and the FMU's C shim (``fmus/c_shim/pythonfmu_shim.c``) returns the worst status logged during the
call: fmi2Error or fmi2Fatal, with the Python instance intact.

Outputs are valid from fmi2EnterInitializationMode on (:class:`OutputsInInitialization`): a master
may read them in initialization mode, after setting parameters and inputs there (libcosim does, to
settle its connections before the first step).
"""

from __future__ import annotations

import functools
import json
import math
import traceback
from typing import TYPE_CHECKING, Any, Callable, Mapping, NoReturn, Protocol, TypeVar

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from fluid import WallPath

from .interface import FmuSpec, check_value

if TYPE_CHECKING:  # snapshots imports this module; the planar gas is imported by its adapter only
    from fluid import FluidConfig
    from fluid.planar import PlanarConfig

    from .snapshots import Snapshot

#: relative tolerance on currentCommunicationPoint against the FMU's own time
TIME_TOLERANCE = 1e-9
#: how a wall moves over a step between the inputs at its ends (parameter wall_motion)
WALL_PATHS = {"linear": WallPath.linear, "hermite": WallPath.hermite}

_VARIABLE_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}


#: a component's figures: ``{"evaluations": {component: n}, "seconds": {component: s}}``
Costs = dict[str, dict[str, float]]
#: a solver's configuration, built from the adapter's JSON parameter ``config``
Configured = TypeVar("Configured", "FluidConfig", "PlanarConfig")


class GasSolver(Protocol):
    """What the adapter mixins use of a gas solver (:class:`fluid.SPHSolver`, :class:`fluid.planar.PlanarSolver`)."""

    @property
    def t(self) -> float: ...
    def fields(self) -> Mapping[str, np.ndarray]: ...
    def diagnostics(self) -> dict[str, Any]: ...
    def save_state(self) -> dict[str, Any]: ...
    def restore_state(self, state: dict[str, Any]) -> None: ...


class FmuCallRejected(Exception):
    """An FMI call was refused with fmi2Error; the reason has been logged."""


def register_interface(slave: Fmi2Slave, spec: FmuSpec) -> None:
    """Register every variable of ``spec`` on ``slave`` (value reference = position in the spec),
    each backed by the slave attribute of the same name, which is set to the spec's start value
    (outputs: 0)."""
    for var in spec.variables:
        if not hasattr(slave, var.name):
            setattr(slave, var.name, var.start if var.start is not None else _zero(var.type))
        slave.register_variable(
            _VARIABLE_TYPES[var.type](
                var.name,
                causality=getattr(Fmi2Causality, var.causality),
                variability=getattr(Fmi2Variability, var.variability),
                description=var.description or None,
            )
        )


def _zero(type_name: str) -> float | int | bool | str:
    zeros: dict[str, float | int | bool | str] = {"Real": 0.0, "Integer": 0, "Boolean": False, "String": ""}
    return zeros[type_name]


def reject(slave: Fmi2Slave, message: str) -> NoReturn:
    """Log ``message`` at fmi2Error and refuse the current FMI call (see :func:`fmi_call`)."""
    _log(slave, message, Fmi2Status.error)
    raise FmuCallRejected(message)


def check_parameters(slave: Fmi2Slave, spec: FmuSpec, where: str) -> None:
    """Reject the call unless every parameter of ``spec`` holds an allowed value."""
    problems = [p for v in spec.of_causality("parameter") if (p := check_value(v, getattr(slave, v.name)))]
    if problems:
        reject(slave, f"{spec.name}: {where}: " + "; ".join(problems))


def fmi_call(failed: object = None) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorate an FMI entry point of an adapter: exceptions become logged fmi2 statuses.

    Parameters
    ----------
    failed
        What the method returns when the call is refused (``do_step``: ``False``).
    """

    def decorate(method: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(method)
        def wrapper(self: Fmi2Slave, *args: Any, **kwargs: Any) -> Any:
            try:
                return method(self, *args, **kwargs)
            except FmuCallRejected:
                pass  # already logged at fmi2Error
            except ValueError as exc:
                _log(self, f"{self.modelName}: {method.__name__}: {exc}", Fmi2Status.error)
            except BaseException:  # noqa: BLE001 - nothing may reach pythonfmu (see module docstring),
                # KeyboardInterrupt included: a Python signal handler that raises runs inside FMU code
                _log(
                    self,
                    f"{self.modelName}: {method.__name__} failed unexpectedly:\n{traceback.format_exc()}",
                    Fmi2Status.fatal,
                )
            return failed

        return wrapper

    return decorate


class OutputsInInitialization:
    """Mixin of an adapter whose outputs come from objects it builds from its parameters.

    Without it the outputs keep their start values (0) until fmi2ExitInitializationMode builds the
    solver, and a master reading them in initialization mode gets those: a fluid's wall pressure
    of 0 instead of the gas's, hence a piston force off by the ambient pressure times the area.
    In initialization mode every get first calls the adapter's ``initial_outputs()`` (wrapped by
    :func:`fmi_call`), which brings the outputs up to date with the parameters and inputs set so
    far, rebuilding only what they changed; a failure there is logged and makes the get return
    fmi2Error (through the C shim).  The adapter's ``exit_initialization_mode`` ends the mode
    (``self._initializing = False``).
    """

    _initializing = False

    def enter_initialization_mode(self) -> None:
        self._initializing = True

    def initial_outputs(self) -> None:
        raise NotImplementedError

    def _refresh_in_initialization(self) -> None:
        if self._initializing:
            self.initial_outputs()

    def get_real(self, vrs: list[int]) -> list[float]:
        self._refresh_in_initialization()
        return super().get_real(vrs)  # type: ignore[misc]  # Fmi2Slave's: the adapter's next base

    def get_integer(self, vrs: list[int]) -> list[int]:
        self._refresh_in_initialization()
        return super().get_integer(vrs)  # type: ignore[misc]  # Fmi2Slave's: the adapter's next base

    def get_boolean(self, vrs: list[int]) -> list[bool]:
        self._refresh_in_initialization()
        return super().get_boolean(vrs)  # type: ignore[misc]  # Fmi2Slave's: the adapter's next base

    def get_string(self, vrs: list[int]) -> list[str]:
        self._refresh_in_initialization()
        return super().get_string(vrs)  # type: ignore[misc]  # Fmi2Slave's: the adapter's next base


def _log(slave: Fmi2Slave, message: str, status: Fmi2Status) -> None:
    # the master's logger treats the message as a printf format
    category = "logStatusError" if status == Fmi2Status.error else "logStatusFatal"
    slave.log(message.replace("%", "%%"), status, category)


class ComponentCosts:
    """The ``component_costs`` output of a solver's adapter: the JSON of the solver's
    per-component ``evaluations`` and ``seconds`` spent in the communication steps, computed
    when read.  The initial particle set is left out (it is also where the process loads the
    compiled kernels), and the work of every rolled-back branch is kept: a restored state takes
    the solver's counters back with it, so the adapter adds what the abandoned branch did."""

    _solver: GasSolver | None = None
    _cost_offset: Costs = {"evaluations": {}, "seconds": {}}

    @property
    def component_costs(self) -> str:
        """JSON of the components' evaluations and seconds in the steps, rolled-back work included."""
        solver = getattr(self, "_solver", None)  # read by register_interface before __init__ ends
        if solver is None:
            return "{}"
        d = solver.diagnostics()
        return json.dumps(
            {
                key: {k: v for k, v in added(d[key], self._cost_offset[key]).items() if v}
                for key in ("evaluations", "seconds")
            },
            sort_keys=True,
        )

    @component_costs.setter
    def component_costs(self, value: object) -> None:
        """Computed when read, never stored (register_interface sets every variable's start)."""

    def _start_cost_report(self) -> None:
        """Count from now on: called once the solver has made its initial particle set."""
        assert self._solver is not None, "the solver is built"
        initial = self._solver.diagnostics()
        self._cost_offset = {key: subtracted({}, initial[key]) for key in ("evaluations", "seconds")}

    def _keep_abandoned_costs(self, saved_solver_state: Mapping[str, Any]) -> None:
        """Before restoring ``saved_solver_state``: keep the work done since it was saved."""
        assert self._solver is not None, "a saved solver state is restored into a solver"
        now = self._solver.diagnostics()
        for key in ("evaluations", "seconds"):
            self._cost_offset[key] = added(self._cost_offset[key], subtracted(now[key], saved_solver_state[key]))


def added(a: Mapping[str, float], b: Mapping[str, float]) -> dict[str, float]:
    return {k: a.get(k, 0) + b.get(k, 0) for k in set(a) | set(b)}


def subtracted(a: Mapping[str, float], b: Mapping[str, float]) -> dict[str, float]:
    return {k: a.get(k, 0) - b.get(k, 0) for k in set(a) | set(b)}


def step_call(
    slave: Fmi2Slave, name: str, current_time: float, step_size: float, tolerance: float
) -> tuple[tuple[float, float], float, float]:
    """``(wall inputs at the step's end, solver time now, solver time at the step's end)`` of a
    doStep of a wall-driven solver's adapter, or a rejection: before initialisation, a step size
    that is not > 0 and finite, a communication point other than the FMU's own time (relative
    ``tolerance``), wall inputs that are not finite."""
    solver = slave._solver
    if solver is None or getattr(slave, "_initializing", False):
        reject(slave, f"{name}: fmi2DoStep before fmi2ExitInitializationMode")
    check_step_call(slave, name, slave._start_time + solver.t, current_time, step_size, tolerance)
    wall_end = checked_wall_inputs(slave, f"{name}: fmi2DoStep")
    return wall_end, solver.t, current_time + step_size - slave._start_time


def check_step_call(
    slave: Fmi2Slave, name: str, now: float, current_time: float, step_size: float, tolerance: float
) -> None:
    """Reject a doStep with a step size that is not > 0 and finite, or a communication point
    other than the FMU's time ``now`` (relative ``tolerance``)."""
    if not (step_size > 0.0 and math.isfinite(step_size)):
        reject(
            slave,
            f"{name}: fmi2DoStep: communicationStepSize = {step_size!r} is not allowed: "
            "allowed values are > 0 and finite",
        )
    if abs(current_time - now) > tolerance * max(abs(now), step_size):
        reject(
            slave,
            f"{name}: fmi2DoStep: currentCommunicationPoint = {current_time!r} is not "
            f"allowed: the FMU is at t = {now!r}; restore a saved state (fmi2SetFMUstate) to "
            "step from another time",
        )


def checked_wall_inputs(slave: Fmi2Slave, where: str) -> tuple[float, float]:
    """The wall inputs ``(wall_displacement, wall_velocity)``, or a rejection if not finite."""
    values = (float(slave.wall_displacement), float(slave.wall_velocity))
    for name, value in zip(("wall_displacement", "wall_velocity"), values):
        if not math.isfinite(value):
            reject(slave, f"{where}: input {name} = {value!r} is not allowed: allowed values are finite")
    return values


def configured(slave: Fmi2Slave, spec: FmuSpec, config_class: type[Configured], name: str, call: str) -> Configured:
    """Check every parameter and build ``config_class.from_mapping`` (``name`` in messages) from
    the JSON parameter ``config`` (in FMI call ``call``); a rejection names what is wrong."""
    check_parameters(slave, spec, call)
    try:
        mapping = json.loads(slave.config)
    except json.JSONDecodeError as exc:
        reject(
            slave,
            f"{spec.name}: {call}: parameter config = {slave.config!r} is not allowed: "
            f"allowed is a JSON object for {name}.from_mapping ({exc})",
        )
    return config_class.from_mapping(mapping)


class SolverFromConfig(OutputsInInitialization, ComponentCosts):
    """The solver of an adapter, built from its ``config`` parameter in initialization mode when
    an output is read (:class:`OutputsInInitialization`) or at fmi2ExitInitializationMode, and
    built again only when ``config`` changed; its cost report counts from then on.  The adapter's
    ``_build_solver(call)`` builds it (and whatever goes with it), ``_publish()`` sets the outputs
    from it, and its ``exit_initialization_mode`` ends the mode (``self._initializing = False``)."""

    _solver: GasSolver | None = None
    _solver_config: str | None = None  # the config parameter the solver was built from
    config: str  # the adapter's parameter

    def _build_solver(self, call: str) -> None:
        raise NotImplementedError

    def _publish(self) -> None:
        raise NotImplementedError

    @fmi_call()
    def initial_outputs(self) -> None:
        """The outputs of the gas the current ``config`` describes (initialization mode)."""
        self._solver_for_config("fmi2GetReal in initialization mode")
        self._publish()

    def _solver_for_config(self, call: str) -> None:
        if self._solver is not None and self._solver_config == self.config:
            return
        self._build_solver(call)
        self._solver_config = self.config
        self._start_cost_report()


def stored_variables(spec: FmuSpec) -> tuple[str, ...]:
    """What a saved state holds: every variable but the cost report (computed from the counters)."""
    return tuple(v.name for v in spec.variables if v.name != "component_costs")


class FluidStateSaving:
    """fmi2GetFMUstate / fmi2SetFMUstate of a gas adapter: its variables (``STORED_VARIABLES``),
    its solver's state, the wall inputs the coming step starts from (``_wall_start``) and the
    snapshots taken (:class:`fmus.snapshots.SnapshotTaking`, whose file follows the restored state)."""

    STORED_VARIABLES: tuple[str, ...] = ()
    _solver: GasSolver | None
    _wall_start: tuple[float, float]
    _snapshots: dict[int, Snapshot]
    _keep_abandoned_costs: Callable[[Mapping[str, Any]], None]  # ComponentCosts'
    _restore_snapshots: Callable[[Mapping[int, Snapshot]], None]  # SnapshotTaking's

    @fmi_call()
    def _get_fmu_state(self) -> dict[str, Any]:
        return {
            "variables": {name: getattr(self, name) for name in self.STORED_VARIABLES},
            "solver": None if self._solver is None else self._solver.save_state(),
            "wall_start": self._wall_start,
            "snapshots": dict(self._snapshots),  # Snapshot objects are immutable: share them
        }

    @fmi_call()
    def _set_fmu_state(self, state: Mapping[str, Any]) -> None:
        for name, value in state["variables"].items():
            setattr(self, name, value)
        if state["solver"] is not None and self._solver is not None:
            self._keep_abandoned_costs(state["solver"])
            self._solver.restore_state(state["solver"])
        self._wall_start = state["wall_start"]
        self._restore_snapshots(state["snapshots"])


class SetupExperiment:
    """fmi2SetupExperiment of a solver's adapter: the FMU's clock starts at the start time."""

    _start_time = 0.0

    @fmi_call()
    def setup_experiment(
        self, start_time: float, stop_time: float | None = None, tolerance: float | None = None
    ) -> None:
        self._start_time = float(start_time)
