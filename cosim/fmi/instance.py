"""What every FMU instance offers the master, whatever its FMI version.

:class:`Instance` drives one co-simulation instance through fmpy's raw ctypes functions with
prebuilt argument arrays (the per-call cost is what the master adds per step), counts every call,
keeps the FMU's log (:mod:`cosim.fmi.logs`), and turns every failure — status Discard, Error or
Fatal, or an exception — into one :class:`~cosim.errors.FMUCallError` naming the instance, the
call, its status, the simulation time and the FMU's own latest messages.

Failed calls constrain what may follow, the same in FMI 2.0 and 3.0: after a call returned Error
the instance may not be terminated (only freed); after Fatal nothing may be called on it again,
``FreeInstance`` included (:attr:`Instance.can_terminate`, :attr:`Instance.fatal`,
:meth:`Instance.free`).

The version subclasses (:mod:`cosim.fmi.fmi2`, :mod:`cosim.fmi.fmi3`) supply the calls; the hot
path is their ``stepper``: set the inputs, ``doStep``, get the outputs, in one Python call.
"""

from __future__ import annotations

import collections
import ctypes
import os
import sys
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Protocol, Sequence, TypeAlias

from ..errors import CosimError, FMUCallError
from .logs import InstanceLog, LogSettings, status_name

#: the key an instance's FMU callbacks carry: ``(FMI version, instance name or id)``
InstanceKey = tuple[str, str | int]
#: a ctypes array of doubles (``fmi2Real``, ``fmi3Float64``): the values of a fast getter or setter
RealArray: TypeAlias = "ctypes.Array[ctypes.c_double]"
#: a ctypes array of value references (``fmi2ValueReference``, ``fmi3ValueReference``)
ReferenceArray: TypeAlias = "ctypes.Array[ctypes.c_uint]"
#: the hot path's ``step(t, h)``: set the inputs, doStep, get the outputs (returned)
StepCall: TypeAlias = "Callable[[float, float], RealArray]"


class VariableView(Protocol):
    """What an instance reads of a model variable (:class:`cosim.fmi.description.Variable`)."""

    @property
    def name(self) -> str: ...
    @property
    def value_reference(self) -> int: ...
    @property
    def type(self) -> str: ...
    @property
    def fmi_type(self) -> str: ...


class FMUView(Protocol):
    """What an instance reads of its FMU (:class:`cosim.fmi.description.FMU`)."""

    fmi_version: str
    model_identifier: str
    model_description: Any  # fmpy's ModelDescription (fmpy ships no annotations)
    log_categories: list[str]
    capabilities: dict[str, bool | int]

    @property
    def name(self) -> str: ...
    def variable(self, name: str) -> VariableView: ...
    @property
    def variables(self) -> Mapping[str, VariableView]: ...
    def flag_name(self, name: str) -> str: ...


class CountsCalls(Protocol):
    """A hot-path call object that counts its own calls (an int attribute is cheapest to bump)."""

    @property
    def calls(self) -> int: ...
    @property
    def call_names(self) -> tuple[str, ...]: ...


#: live instances by the key the FMU's callbacks carry (FMI 2.0: instance name; FMI 3.0: an id)
LIVE: dict[InstanceKey, Instance] = {}
#: instances that returned Fatal: FMI allows no further call on them, FreeInstance included, so
#: they are never freed and their library stays loaded; kept here so that the callbacks the FMU
#: was given stay valid until the process ends
ABANDONED: list[Instance] = []
#: the status values of fmi2Error/fmi3Error and fmi2Fatal/fmi3Fatal (the same in both versions)
ERROR, FATAL = 3, 4


class Instance:
    """One instance of an FMU: calls, call counts, captured log, readable failures."""

    #: the FMI function names of the master's operations, filled by each version
    CALLS: dict[str, str] = {}

    def __init__(self, fmu: FMUView, instance_name: str, log: LogSettings) -> None:
        base, k = instance_name, 2
        while instance_name in {inst.name for inst in LIVE.values()}:  # unique names: logs name them
            instance_name, k = f"{base}#{k}", k + 1
        self.fmu: FMUView = fmu
        self.name: str = instance_name
        self.log_settings = log
        self.log = InstanceLog(instance_name, fmu.fmi_version, log)
        self._counts: collections.Counter[str] = collections.Counter()
        self._hot_io: list[CountsCalls] = []  # objects that count their own calls (a plain int is cheapest)
        self.time: float | None = None
        self._states: list[ctypes.c_void_p] = []
        self._free = False
        self.worst_status = 0  #: the worst status any call returned (Error: no terminate; Fatal: no call)

    # -- what each FMI version supplies ---------------------------------------------------------

    _key: InstanceKey
    _slave: Any  # fmpy's FMU2Slave / FMU3Slave
    _fn: dict[str, Callable[..., Any]]  # fmpy's raw ctypes functions by FMI name
    _c: ctypes.c_void_p  # the instance handle the FMU returned
    _experiment: tuple[float, float | None, float | None]

    def _set_typed(self, fmi_type: str, vrs: list[int], values: list[Any]) -> None:
        raise NotImplementedError

    def _real_io(self, names: Sequence[str], setter: bool, count: bool = True) -> CountedCall:
        raise NotImplementedError

    def _get_state(self) -> ctypes.c_void_p:
        raise NotImplementedError

    def _free_state(self, state: ctypes.c_void_p) -> None:
        raise NotImplementedError

    def _free_instance(self) -> None:
        raise NotImplementedError

    # -- errors and counts ---------------------------------------------------------------------

    def _error(self, call: str, status: int | str, detail: str = "") -> FMUCallError:
        if isinstance(status, int):
            self.worst_status = max(self.worst_status, status)
        return FMUCallError(
            self.name,
            call,
            self.time,
            status_name(self.fmu.fmi_version, status),
            self.log.recent_lines(),
            detail,
            omitted=self.log.omitted(),
            logging_on=self.log_settings.on,
        )

    def _check(self, name: str, status: int) -> int:
        if status > 1:  # worse than Warning
            raise self._error(name, status)
        return status

    @property
    def can_terminate(self) -> bool:
        """Terminate is allowed: the instance is live and no call returned Error or worse."""
        return not self._free and self.worst_status < ERROR

    @property
    def fatal(self) -> bool:
        """A call returned Fatal: FMI allows no further call on this instance."""
        return self.worst_status >= FATAL

    def _call(self, name: str, *args: Any) -> int:
        if self.fatal:
            raise CosimError(
                f"FMU '{self.name}': {name} not called: the FMU returned "
                f"{status_name(self.fmu.fmi_version, FATAL)} earlier, after which FMI "
                f"{self.fmu.fmi_version} allows no further call"
            )
        self._counts[name] += 1
        try:
            status = self._fn[name](*args)
        except Exception as exc:  # noqa: BLE001 - ctypes argument errors, FMU exceptions
            raise self._error(name, "exception", str(exc)) from exc
        return self._check(name, status)

    @property
    def counts(self) -> collections.Counter[str]:
        """Calls made so far, by FMI function name."""
        counts = collections.Counter(self._counts)
        for io in self._hot_io:
            if io.calls:
                for name in io.call_names:
                    counts[name] += io.calls
            for name, calls in getattr(io, "extra_calls", {}).items():
                if calls:
                    counts[name] += calls
        return counts

    @property
    def call_count(self) -> int:
        return sum(self.counts.values())

    # -- variables -----------------------------------------------------------------------------

    def set_values(self, values: Mapping[str, object]) -> None:
        """Set variables of any type by name (parameters, start values); one call per type."""
        by_type: dict[str, list[tuple[int, object]]] = collections.defaultdict(list)
        for name, value in values.items():
            var = self.fmu.variable(name)
            by_type[var.fmi_type].append((var.value_reference, _convert(var, value, self.fmu.name)))
        for fmi_type, items in by_type.items():
            self._set_typed(fmi_type, [vr for vr, _ in items], [v for _, v in items])

    def get_reals(self, names: Sequence[str]) -> list[float]:
        self._counts[self.CALLS["get_real"]] += 1
        return list(self.real_getter(names, count=False)())

    def real_setter(self, names: Sequence[str]) -> CountedCall:
        """A fast setter for fixed Real variables: ``values`` array, then ``set()`` (one FMI call)."""
        return self._real_io(names, setter=True)

    def real_getter(self, names: Sequence[str], count: bool = True) -> CountedCall:
        """A fast getter for fixed Real variables: ``get()`` fills and returns the ``values`` array."""
        return self._real_io(names, setter=False, count=count)

    def _vrs(self, names: Iterable[str]) -> list[int]:
        return [self.fmu.variable(n).value_reference for n in names]

    # -- life cycle ----------------------------------------------------------------------------

    def setup(self, start_time: float, stop_time: float | None = None, tolerance: float | None = None) -> None:
        """Start time, stop time (``stopTimeDefined`` when given) and relative tolerance
        (``toleranceDefined`` when given), as FMPy passes them."""
        self.time = start_time
        self._experiment = (start_time, stop_time, tolerance)

    def free(self) -> None:
        """Free saved states and the instance; safe to call twice.

        After Fatal nothing is called: the instance is abandoned, not freed, and its library stays
        loaded until the process ends. pythonfmu 0.7, for one, has already released the Python
        objects of an instance that raised, and releases them again when it is freed.
        """
        if self._free:
            return
        if self.fatal:
            self._free = True
            ABANDONED.append(self)
            LIVE.pop(self._key, None)
            return
        for state in list(self._states):
            self.free_state(state)
        self._free = True
        self._counts[self.CALLS["free"]] += 1
        try:
            self._free_instance()
            # unload now, as fmpy's freeInstance does: left loaded, a pythonfmu binary's static
            # destructors run after the interpreter is finalised and can corrupt the heap at exit
            self._slave.freeLibrary()
        finally:
            LIVE.pop(self._key, None)

    def get_state(self) -> ctypes.c_void_p:
        """Save the complete FMU state into a fresh state object (never reuse one: it leaks)."""
        if not self.fmu.capabilities["canGetAndSetFMUstate"]:
            raise CosimError(
                f"FMU '{self.name}' does not declare {self.fmu.flag_name('canGetAndSetFMUstate')}; "
                "its state cannot be saved"
            )
        state = self._get_state()
        self._states.append(state)
        return state

    def free_state(self, state: ctypes.c_void_p) -> None:
        self._free_state(state)
        self._states.remove(state)


def forget_resource_import_path(unzip_dir: str | os.PathLike[str]) -> None:
    """Undo pythonfmu's ``sys.path.insert(0, <fmu>/resources)`` once its slave module is imported.

    Left in place, it shadows installed packages for the rest of the process (the resources hold a
    copy of ``pythonfmu``) and is inherited by every child process (multiprocessing passes
    ``sys.path`` on), which then imports from an unzipped folder that may since have been deleted.
    """
    resources = str(Path(unzip_dir) / "resources")
    sys.path[:] = [entry for entry in sys.path if entry != resources]


def step_failed(instance: Instance, call: str, status: int | str, t: float, h: float) -> FMUCallError:
    instance.time = t
    return instance._error(call, status, f"step from t = {t!r} by {h!r}")


def _convert(var: VariableView, value: Any, fmu_name: str) -> float | bool | str | int:
    try:
        if var.type == "Real" or var.fmi_type == "Float32":
            return float(value)
        if var.fmi_type == "Boolean":
            if not isinstance(value, bool):
                raise ValueError
            return value
        if var.fmi_type == "String":
            return str(value)
        if isinstance(value, bool) or int(value) != value:  # the integer and enumeration types
            raise ValueError
        return int(value)
    except (TypeError, ValueError):
        raise CosimError(f"FMU '{fmu_name}': {var.name} = {value!r} is not a valid {var.fmi_type}") from None


class CountedCall:
    """One repeated call with prebuilt arrays; ``calls`` counts it, ``call_names`` names it."""

    __slots__ = ("values", "calls", "call_names", "_run", "_instance")

    def __init__(
        self, instance: Instance, call_name: str, values: RealArray, run: Callable[[], int], count: bool = True
    ) -> None:
        self._instance, self.values, self._run = instance, values, run
        self.call_names = (call_name,)
        self.calls = 0
        if count:
            instance._hot_io.append(self)

    def __call__(self) -> RealArray:
        self.calls += 1
        try:
            status = self._run()
        except Exception as exc:  # noqa: BLE001
            raise self._instance._error(self.call_names[0], "exception", str(exc)) from exc
        if status > 1:
            raise self._instance._error(self.call_names[0], status)
        return self.values
