"""FMI 3.0 co-simulation instances through fmpy's raw ``fmi3*`` functions.

The master instantiates with ``eventModeUsed = false`` and ``earlyReturnAllowed = false``: a doStep
always reaches its end, and a step that comes back early or asks to terminate is a failure named
as such. The log callback carries the instance's key as ``instanceEnvironment``.

Input interpolation: FMI 3.0 has no input derivatives. An FMU that declares
``providesIntermediateUpdate`` and ``intermediateUpdate="true"`` on an input calls the master
back inside ``doStep``; when it asks for inputs (``intermediateVariableSetRequested``) the master
sets the input ramped linearly over the step, ``u(t) = u(tc) + du (t - tc)`` — what an FMI 2.0
FMU computes from ``fmi2SetRealInputDerivatives``.
"""

from __future__ import annotations

import ctypes
import itertools
import os
from typing import Any, Callable, Sequence

from fmpy import fmi3

from ..errors import FMUCallError
from .instance import LIVE, CountedCall, FMUView, Instance, RealArray, forget_resource_import_path, step_failed
from .logs import LogSettings, debug_logging

_KEYS = itertools.count(1)


def _dispatch_log(env: int, status: int, category: bytes, message: bytes) -> None:
    inst = LIVE.get(("3.0", env))
    if inst is not None:
        inst.log.add(status, category, message)


def _dispatch_update(
    env: int,
    time: float,
    set_requested: bool,
    get_allowed: bool,
    step_finished: bool,
    can_return_early: bool,
    early: ctypes._Pointer[ctypes.c_bool],
    early_time: ctypes._Pointer[ctypes.c_double],
) -> None:
    inst = LIVE.get(("3.0", env))
    if early:
        early[0] = False
    if isinstance(inst, Instance3) and set_requested and inst._ramp is not None:
        inst._ramp(time)


_LOGGER = fmi3.fmi3LogMessageCallback(_dispatch_log)
_UPDATE = fmi3.fmi3IntermediateUpdateCallback(_dispatch_update)
_NO_UPDATE = fmi3.fmi3IntermediateUpdateCallback()

_INTEGERS = {
    "Int8": fmi3.fmi3Int8,
    "UInt8": fmi3.fmi3UInt8,
    "Int16": fmi3.fmi3Int16,
    "UInt16": fmi3.fmi3UInt16,
    "Int32": fmi3.fmi3Int32,
    "UInt32": fmi3.fmi3UInt32,
    "Int64": fmi3.fmi3Int64,
    "UInt64": fmi3.fmi3UInt64,
    "Enumeration": fmi3.fmi3Int64,
}
_SETTERS = {
    "Float64": ("fmi3SetFloat64", fmi3.fmi3Float64),
    "Float32": ("fmi3SetFloat32", fmi3.fmi3Float32),
    "Boolean": ("fmi3SetBoolean", fmi3.fmi3Boolean),
    "String": ("fmi3SetString", fmi3.fmi3String),
    **{name: (f"fmi3Set{'Int64' if name == 'Enumeration' else name}", ctype) for name, ctype in _INTEGERS.items()},
}


class Instance3(Instance):
    CALLS = {"free": "fmi3FreeInstance", "get_real": "fmi3GetFloat64"}

    def __init__(
        self,
        fmu: FMUView,
        instance_name: str,
        unzip_dir: str,
        log: LogSettings,
        interpolated_inputs: Sequence[str] = (),
    ) -> None:
        super().__init__(fmu, instance_name, log)
        self._key = ("3.0", next(_KEYS))
        self._ramp: Callable[[float], None] | None = (
            None  #: while an interpolating step runs: sets the inputs at an intermediate time
        )
        self._slave = fmi3.FMU3Slave(
            guid=fmu.model_description.guid,
            unzipDirectory=unzip_dir,
            modelIdentifier=fmu.model_identifier,
            instanceName=self.name,
        )
        self._fn = self._slave._functions
        LIVE[self._key] = self
        required = self._vrs(interpolated_inputs)
        resources = (os.path.join(unzip_dir, "resources") + os.path.sep).encode()
        logging_on, categories = debug_logging(log, fmu.log_categories)
        self._counts["fmi3InstantiateCoSimulation"] += 1
        try:
            instance = self._fn["fmi3InstantiateCoSimulation"](
                self.name.encode(),
                fmu.model_description.guid.encode(),
                resources,
                False,
                logging_on,
                False,
                False,
                (fmi3.fmi3ValueReference * len(required))(*required),
                len(required),
                self._key[1],
                _LOGGER,
                _UPDATE if required else _NO_UPDATE,
            )
        except Exception as exc:  # noqa: BLE001
            LIVE.pop(self._key, None)
            raise self._error("fmi3InstantiateCoSimulation", "exception", str(exc)) from exc
        forget_resource_import_path(unzip_dir)
        if not instance:
            LIVE.pop(self._key, None)
            raise self._error("fmi3InstantiateCoSimulation", "NULL")
        self._c = ctypes.c_void_p(instance)
        if categories:
            names = (fmi3.fmi3String * len(categories))(*[c.encode() for c in categories])
            self._call("fmi3SetDebugLogging", self._c, True, len(categories), names)
        self._event, self._terminate, self._early = fmi3.fmi3Boolean(), fmi3.fmi3Boolean(), fmi3.fmi3Boolean()
        self._last_time = fmi3.fmi3Float64()

    # -- life cycle ----------------------------------------------------------------------------

    def enter_initialization(self) -> None:
        start, stop, tolerance = self._experiment
        self._call(
            "fmi3EnterInitializationMode",
            self._c,
            tolerance is not None,
            tolerance or 0.0,
            start,
            stop is not None,
            stop if stop is not None else 0.0,
        )

    def exit_initialization(self) -> None:
        self._call("fmi3ExitInitializationMode", self._c)

    def terminate(self) -> None:
        self._call("fmi3Terminate", self._c)

    def _free_instance(self) -> None:
        self._fn["fmi3FreeInstance"](self._c)

    # -- variables -----------------------------------------------------------------------------

    def _set_typed(self, fmi_type: str, vrs: list[int], values: list[Any]) -> None:
        name, ctype = _SETTERS[fmi_type]
        if fmi_type == "String":
            values = [v.encode() for v in values]
        n = len(vrs)
        self._call(name, self._c, (fmi3.fmi3ValueReference * n)(*vrs), n, (ctype * n)(*values), n)

    def _real_io(self, names: Sequence[str], setter: bool, count: bool = True) -> CountedCall:
        n = len(names)
        vrs = (fmi3.fmi3ValueReference * n)(*self._vrs(names))
        values = (fmi3.fmi3Float64 * n)()
        name = "fmi3SetFloat64" if setter else "fmi3GetFloat64"
        fn, c = self._fn[name], self._c
        return CountedCall(self, name, values, lambda: fn(c, vrs, n, values, n), count)

    def get_strings(self, names: Sequence[str]) -> list[str]:
        n = len(names)
        values = (fmi3.fmi3String * n)()
        self._call("fmi3GetString", self._c, (fmi3.fmi3ValueReference * n)(*self._vrs(names)), n, values, n)
        return [(v or b"").decode("utf-8", "replace") for v in values]

    def stepper(
        self,
        inputs: Sequence[str],
        outputs: Sequence[str],
        input_values: RealArray | None = None,
        output_values: RealArray | None = None,
        start_values: RealArray | None = None,
    ) -> Stepper3:
        """The hot path: ``step(t, h)`` = set inputs, fmi3DoStep, get outputs (:class:`Stepper3`)."""
        return Stepper3(self, inputs, outputs, input_values, output_values, start_values)

    # -- stepping and state --------------------------------------------------------------------

    def _step_outcome(self, status: int, t: float, h: float) -> FMUCallError | None:
        """The failure of a doStep that returned ``status`` (None when it reached t + h)."""
        if status > 1:
            return step_failed(self, "fmi3DoStep", status, t, h)
        if self._terminate.value:
            return step_failed(self, "fmi3DoStep", "terminateSimulation", t, h)
        if self._early.value:
            return step_failed(self, "fmi3DoStep", f"early return at t = {self._last_time.value!r}", t, h)
        return None

    def do_step(self, t: float, h: float) -> None:
        self.time = t
        self._counts["fmi3DoStep"] += 1
        status = self._fn["fmi3DoStep"](
            self._c,
            t,
            h,
            True,
            ctypes.byref(self._event),
            ctypes.byref(self._terminate),
            ctypes.byref(self._early),
            ctypes.byref(self._last_time),
        )
        failure = self._step_outcome(status, t, h)
        if failure is not None:
            raise failure
        self.time = t + h

    def _get_state(self) -> ctypes.c_void_p:
        state = fmi3.fmi3FMUState()
        self._call("fmi3GetFMUState", self._c, ctypes.byref(state))
        return state

    def set_state(self, state: ctypes.c_void_p) -> None:
        self._call("fmi3SetFMUState", self._c, state)

    def _free_state(self, state: ctypes.c_void_p) -> None:
        self._call("fmi3FreeFMUState", self._c, ctypes.byref(state))


class Stepper3:
    """Set inputs, step, get outputs: the FMI 3.0 hot path (see :class:`cosim.fmi.fmi2.Stepper2`).

    With ``start_values`` the inputs are set to their values at the start of the step and, at every
    intermediate update the FMU asks inputs for, to ``start + (inputs - start) / h * (t - tc)``.
    """

    __slots__ = ("inputs", "outputs", "starts", "step", "_count", "call_names")

    def __init__(
        self,
        instance: Instance3,
        inputs: Sequence[str],
        outputs: Sequence[str],
        input_values: RealArray | None = None,
        output_values: RealArray | None = None,
        start_values: RealArray | None = None,
    ) -> None:
        real, vr = fmi3.fmi3Float64, fmi3.fmi3ValueReference
        n_in, n_out = len(inputs), len(outputs)
        in_vrs = (vr * n_in)(*instance._vrs(inputs))
        out_vrs = (vr * n_out)(*instance._vrs(outputs))
        self.inputs = in_values = input_values if input_values is not None else (real * n_in)()
        self.outputs = out_values = output_values if output_values is not None else (real * n_out)()
        self.starts = start_values
        fn = instance._fn
        c, set_f64, do_step, get_f64 = instance._c, fn["fmi3SetFloat64"], fn["fmi3DoStep"], fn["fmi3GetFloat64"]
        flags = [ctypes.pointer(x) for x in (instance._event, instance._terminate, instance._early)]
        event, terminate, early = flags
        last = ctypes.pointer(instance._last_time)
        terminated, returned_early = instance._terminate, instance._early
        interpolating = start_values is not None
        set_values = start_values if start_values is not None else in_values  # start_values when interpolating
        slopes, ramped = (real * n_in)(), (real * n_in)()
        counts = {"steps": 0, "ramps": 0}
        step_start = 0.0  # tc, the start of the step being taken

        def ramp_to(time: float) -> None:
            counts["ramps"] += 1
            tc = step_start
            for i in range(n_in):
                ramped[i] = set_values[i] + slopes[i] * (time - tc)
            set_f64(c, in_vrs, n_in, ramped, n_in)

        def step(t: float, h: float) -> RealArray:
            nonlocal step_start
            counts["steps"] += 1
            if interpolating:
                for i in range(n_in):
                    slopes[i] = (in_values[i] - set_values[i]) / h
                step_start = t
                instance._ramp = ramp_to
            status = set_f64(c, in_vrs, n_in, set_values, n_in)
            if status > 1:
                raise step_failed(instance, "fmi3SetFloat64", status, t, h)
            status = do_step(c, t, h, True, event, terminate, early, last)
            if status > 1 or terminated.value or returned_early.value:
                failure = instance._step_outcome(status, t, h)
                assert failure is not None  # the condition above is the one _step_outcome tests
                raise failure
            status = get_f64(c, out_vrs, n_out, out_values, n_out)
            if status > 1:
                raise step_failed(instance, "fmi3GetFloat64", status, t + h, h)
            return out_values

        self.step = step
        self.call_names = ("fmi3SetFloat64", "fmi3DoStep", "fmi3GetFloat64")
        self._count = counts
        instance._hot_io.append(self)

    @property
    def calls(self) -> int:
        return self._count["steps"]

    @property
    def extra_calls(self) -> dict[str, int]:
        """fmi3SetFloat64 calls made inside steps, at the FMU's intermediate updates."""
        return {"fmi3SetFloat64": self._count["ramps"]}

    def __call__(self, t: float, h: float) -> RealArray:
        return self.step(t, h)
