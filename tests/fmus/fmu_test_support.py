"""Driving built FMUs through fmpy's low-level API, with the FMU's log captured."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass, field
from pathlib import Path

import fmpy
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy

from fmus.specs import SPECS

FMI2_OK, FMI2_WARNING, FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL = range(5)


@dataclass
class LoggedSlave:
    """An instantiated FMU plus every message it logged as (status, category, text)."""

    fmu: FMU2Slave
    name: str
    messages: list = field(default_factory=list)

    def vr(self, variable: str) -> int:
        return SPECS[self.name].value_reference(variable)

    def set(self, **values) -> None:
        for variable, value in values.items():
            vr = [self.vr(variable)]
            kind = SPECS[self.name].variable(variable).type
            if kind == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif kind == "Integer":
                self.fmu.setInteger(vr, [int(value)])
            elif kind == "String":
                self.fmu.setString(vr, [str(value)])
            else:
                self.fmu.setBoolean(vr, [bool(value)])

    def real(self, *variables: str) -> list[float]:
        return self.fmu.getReal([self.vr(v) for v in variables])

    def integer(self, *variables: str) -> list[int]:
        return self.fmu.getInteger([self.vr(v) for v in variables])

    def initialize(self, start_time: float = 0.0, **parameters) -> None:
        self.fmu.setupExperiment(startTime=start_time)
        self.set(**parameters)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def errors(self) -> list[str]:
        return [text for status, _, text in self.messages if status >= FMI2_ERROR]

    def free(self) -> None:
        self.fmu.freeInstance()


def call_status(call, *args) -> int:
    """The fmi2Status a call returned (fmpy raises for anything worse than fmi2Warning)."""
    try:
        call(*args)
    except FMICallException as exc:
        return exc.status
    return FMI2_OK


# fmpy's logger proxy (it formats the printf-style messages) keeps ONE Python logger for the whole
# process, set by the latest addLoggerProxy call (cosim/fmi/fmi2.py makes such calls too).  So a
# single recorder dispatches on componentEnvironment, unique per instance, and every open_slave
# re-installs it.
_RECORDERS: dict[int, list] = {}


UNCLAIMED: list = []  # messages of instances not opened here (fmpy.simulate_fmu's default callbacks)


def _record(env, instance, status, category, message):
    _RECORDERS.get(env, UNCLAIMED).append((status, (category or b"").decode(), message.decode()))


_RECORD_CALLBACK = fmi2CallbackLoggerTYPE(_record)


def open_slave(unzipped: Path, name: str, instance_name: str = "instance", logging_on: bool = False) -> LoggedSlave:
    """Instantiate the FMU extracted at ``unzipped`` with a logger that records its messages."""
    md = fmpy.read_model_description(str(unzipped))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped), modelIdentifier=name, instanceName=instance_name)
    slave = LoggedSlave(fmu, name)
    key = len(_RECORDERS) + 1
    _RECORDERS[key] = slave.messages
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _RECORD_CALLBACK
    callbacks.allocateMemory = fmpy.fmi2.defaultCallbacks.allocateMemory
    callbacks.freeMemory = fmpy.fmi2.defaultCallbacks.freeMemory
    callbacks.componentEnvironment = key
    addLoggerProxy(ctypes.byref(callbacks))
    slave._callbacks = callbacks  # the FMU keeps a pointer to it: keep it alive with the instance
    fmu.instantiate(callbacks=callbacks, loggingOn=logging_on)
    return slave
