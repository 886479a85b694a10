"""FMI 2.0 co-simulation instances through fmpy's raw ``fmi2*`` functions.

The logger: fmpy's native proxy (``addLoggerProxy``) formats an FMU's printf-style message and
keeps *one* Python logger for the whole process, so a single logger dispatches each message to its
instance by instance name.

Input interpolation: ``fmi2SetRealInputDerivatives`` with order 1 (FMI 2.0 §4.2.1: the input is
``u(t) = u(tc) + du (t - tc)`` over the step), only for FMUs declaring ``canInterpolateInputs``.
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Any, Callable, Sequence

import fmpy
from fmpy import fmi2

from .instance import (
    LIVE,
    CountedCall,
    FMUView,
    Instance,
    RealArray,
    ReferenceArray,
    StepCall,
    forget_resource_import_path,
    step_failed,
)
from .logs import LogSettings, debug_logging

try:
    from fmpy.logging import addLoggerProxy as _add_logger_proxy
except Exception:  # noqa: BLE001 - the proxy is an optional native helper of fmpy
    _add_logger_proxy = None


def _dispatch_log(env: object, instance_name: bytes | None, status: int, category: bytes, message: bytes) -> None:
    name = (instance_name or b"").decode("utf-8", "replace")
    inst = LIVE.get(("2.0", name))
    if inst is not None:
        inst.log.add(status, category, message)


_LOGGER = fmi2.fmi2CallbackLoggerTYPE(_dispatch_log)

_SETTERS = {
    "Real": ("fmi2SetReal", fmi2.fmi2Real),
    "Integer": ("fmi2SetInteger", fmi2.fmi2Integer),
    "Enumeration": ("fmi2SetInteger", fmi2.fmi2Integer),
    "Boolean": ("fmi2SetBoolean", fmi2.fmi2Boolean),
    "String": ("fmi2SetString", fmi2.fmi2String),
}


class Instance2(Instance):
    CALLS = {"free": "fmi2FreeInstance", "get_real": "fmi2GetReal"}

    def __init__(self, fmu: FMUView, instance_name: str, unzip_dir: str, log: LogSettings) -> None:
        super().__init__(fmu, instance_name, log)
        self._key = ("2.0", self.name)
        self._slave = fmi2.FMU2Slave(
            guid=fmu.model_description.guid,
            unzipDirectory=unzip_dir,
            modelIdentifier=fmu.model_identifier,
            instanceName=self.name,
        )
        self._fn = self._slave._functions
        self._callbacks = fmi2.fmi2CallbackFunctions()
        self._callbacks.logger = _LOGGER
        self._callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self._callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmpy.free)
        if _add_logger_proxy is not None:
            _add_logger_proxy(ctypes.byref(self._callbacks))
        LIVE[self._key] = self
        resources = (Path(unzip_dir) / "resources").as_uri().encode()
        logging_on, categories = debug_logging(log, fmu.log_categories)
        self._counts["fmi2Instantiate"] += 1
        try:
            component = self._fn["fmi2Instantiate"](
                self.name.encode(),
                fmi2.fmi2CoSimulation,
                fmu.model_description.guid.encode(),
                resources,
                ctypes.byref(self._callbacks),
                fmi2.fmi2False,
                fmi2.fmi2True if logging_on else fmi2.fmi2False,
            )
        except Exception as exc:  # noqa: BLE001
            LIVE.pop(self._key, None)
            raise self._error("fmi2Instantiate", "exception", str(exc)) from exc
        forget_resource_import_path(unzip_dir)
        if not component:
            LIVE.pop(self._key, None)
            raise self._error("fmi2Instantiate", "NULL")
        self._c = ctypes.c_void_p(component)
        if categories:
            names = (fmi2.fmi2String * len(categories))(*[c.encode() for c in categories])
            self._call("fmi2SetDebugLogging", self._c, fmi2.fmi2True, len(categories), names)

    # -- life cycle ----------------------------------------------------------------------------

    def setup(self, start_time: float, stop_time: float | None = None, tolerance: float | None = None) -> None:
        super().setup(start_time, stop_time, tolerance)
        self._call(
            "fmi2SetupExperiment",
            self._c,
            tolerance is not None,
            tolerance or 0.0,
            start_time,
            stop_time is not None,
            stop_time if stop_time is not None else 0.0,
        )

    def enter_initialization(self) -> None:
        self._call("fmi2EnterInitializationMode", self._c)

    def exit_initialization(self) -> None:
        self._call("fmi2ExitInitializationMode", self._c)

    def terminate(self) -> None:
        self._call("fmi2Terminate", self._c)

    def _free_instance(self) -> None:
        self._fn["fmi2FreeInstance"](self._c)

    # -- variables -----------------------------------------------------------------------------

    def _set_typed(self, fmi_type: str, vrs: list[int], values: list[Any]) -> None:
        name, ctype = _SETTERS[fmi_type]
        if fmi_type == "String":
            values = [v.encode() for v in values]
        elif fmi_type == "Boolean":
            values = [fmi2.fmi2True if v else fmi2.fmi2False for v in values]
        self._call(name, self._c, (fmi2.fmi2ValueReference * len(vrs))(*vrs), len(vrs), (ctype * len(vrs))(*values))

    def _real_io(self, names: Sequence[str], setter: bool, count: bool = True) -> CountedCall:
        n = len(names)
        vrs = (fmi2.fmi2ValueReference * n)(*self._vrs(names))
        values = (fmi2.fmi2Real * n)()
        name = "fmi2SetReal" if setter else "fmi2GetReal"
        fn, c = self._fn[name], self._c
        return CountedCall(self, name, values, lambda: fn(c, vrs, n, values), count)

    def get_strings(self, names: Sequence[str]) -> list[str]:
        """String variables by name (e.g. a cost report an FMU computes when it is read)."""
        vrs = (fmi2.fmi2ValueReference * len(names))(*self._vrs(names))
        values = (fmi2.fmi2String * len(names))()
        self._call("fmi2GetString", self._c, vrs, len(names), values)
        return [(v or b"").decode("utf-8", "replace") for v in values]

    def stepper(
        self,
        inputs: Sequence[str],
        outputs: Sequence[str],
        input_values: RealArray | None = None,
        output_values: RealArray | None = None,
        start_values: RealArray | None = None,
    ) -> Stepper2:
        """The hot path: ``step(t, h)`` = set inputs, fmi2DoStep, get outputs (:class:`Stepper2`)."""
        return Stepper2(self, inputs, outputs, input_values, output_values, start_values)

    # -- stepping and state --------------------------------------------------------------------

    def do_step(self, t: float, h: float) -> None:
        self.time = t  # the time a failure is reported at: the start of the failed step
        self._counts["fmi2DoStep"] += 1
        try:
            status = self._fn["fmi2DoStep"](self._c, t, h, 1)
        except Exception as exc:  # noqa: BLE001
            raise self._error("fmi2DoStep", "exception", f"{exc}; step from t = {t!r} by {h!r}") from exc
        if status > 1:
            raise self._error("fmi2DoStep", status, f"step from t = {t!r} by {h!r}")
        self.time = t + h

    def _get_state(self) -> ctypes.c_void_p:
        state = fmi2.fmi2FMUstate()
        self._call("fmi2GetFMUstate", self._c, ctypes.byref(state))
        return state

    def set_state(self, state: ctypes.c_void_p) -> None:
        self._call("fmi2SetFMUstate", self._c, state)

    def _free_state(self, state: ctypes.c_void_p) -> None:
        self._call("fmi2FreeFMUstate", self._c, ctypes.byref(state))


class Stepper2:
    """Set inputs, step, get outputs: raw FMI calls behind one Python call.

    ``step`` is a closure, not a bound method or ``__call__``: its names are cell variables, which
    Python reads faster than attributes, and this is the master's hot path (two calls per coupling
    step). ``inputs`` hold the values at the *end* of the coming step. With ``start_values`` (an
    FMU declaring ``canInterpolateInputs``) the inputs are set to ``start_values`` — their values
    at the start of the step — with the order-1 derivatives ``(inputs - start_values) / h``, so
    the FMU sees them linear over the step.
    """

    __slots__ = ("inputs", "outputs", "starts", "step", "_count", "call_names")

    def __init__(
        self,
        instance: Instance2,
        inputs: Sequence[str],
        outputs: Sequence[str],
        input_values: RealArray | None = None,
        output_values: RealArray | None = None,
        start_values: RealArray | None = None,
    ) -> None:
        real, vr = fmi2.fmi2Real, fmi2.fmi2ValueReference
        n_in, n_out = len(inputs), len(outputs)
        in_vrs = (vr * n_in)(*instance._vrs(inputs))
        out_vrs = (vr * n_out)(*instance._vrs(outputs))
        self.inputs = in_values = input_values if input_values is not None else (real * n_in)()
        self.outputs = out_values = output_values if output_values is not None else (real * n_out)()
        self.starts = start_values
        fn = instance._fn
        c, set_real, do_step, get_real = instance._c, fn["fmi2SetReal"], fn["fmi2DoStep"], fn["fmi2GetReal"]
        calls = 0

        def step(t: float, h: float) -> RealArray:
            nonlocal calls
            calls += 1
            # statuses > fmi2Warning are failures; pythonfmu turns exceptions into fmi2Error itself
            status = set_real(c, in_vrs, n_in, in_values)
            if status > 1:
                raise step_failed(instance, "fmi2SetReal", status, t, h)
            status = do_step(c, t, h, 1)
            if status > 1:
                raise step_failed(instance, "fmi2DoStep", status, t, h)
            status = get_real(c, out_vrs, n_out, out_values)
            if status > 1:
                raise step_failed(instance, "fmi2GetReal", status, t + h, h)
            return out_values

        self.call_names: tuple[str, ...] = ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal")
        count: Callable[[], int] = lambda: calls  # noqa: E731
        run: StepCall = step
        if start_values is not None:
            run, count = _interpolating(instance, in_vrs, n_in, out_vrs, n_out, in_values, out_values, start_values)
            self.call_names += ("fmi2SetRealInputDerivatives",)
        self.step, self._count = run, count
        instance._hot_io.append(self)

    @property
    def calls(self) -> int:
        return self._count()

    def __call__(self, t: float, h: float) -> RealArray:
        return self.step(t, h)


def _interpolating(
    instance: Instance2,
    in_vrs: ReferenceArray,
    n_in: int,
    out_vrs: ReferenceArray,
    n_out: int,
    in_values: RealArray,
    out_values: RealArray,
    starts: RealArray,
) -> tuple[StepCall, Callable[[], int]]:
    """The interpolating ``step`` closure and its call counter."""
    fn = instance._fn
    c, set_real, do_step, get_real = instance._c, fn["fmi2SetReal"], fn["fmi2DoStep"], fn["fmi2GetReal"]
    set_derivatives = fn["fmi2SetRealInputDerivatives"]
    orders = (fmi2.fmi2Integer * n_in)(*([1] * n_in))
    slopes = (fmi2.fmi2Real * n_in)()
    calls = 0

    def step(t: float, h: float) -> RealArray:
        nonlocal calls
        calls += 1
        for i in range(n_in):
            slopes[i] = (in_values[i] - starts[i]) / h
        status = set_real(c, in_vrs, n_in, starts)
        if status > 1:
            raise step_failed(instance, "fmi2SetReal", status, t, h)
        status = set_derivatives(c, in_vrs, n_in, orders, slopes)
        if status > 1:
            raise step_failed(instance, "fmi2SetRealInputDerivatives", status, t, h)
        status = do_step(c, t, h, 1)
        if status > 1:
            raise step_failed(instance, "fmi2DoStep", status, t, h)
        status = get_real(c, out_vrs, n_out, out_values)
        if status > 1:
            raise step_failed(instance, "fmi2GetReal", status, t + h, h)
        return out_values

    return step, lambda: calls
