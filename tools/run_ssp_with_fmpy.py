"""Run an SSP 1.0 package of FMI 2.0 co-simulation FMUs with FMPy at a fixed step (Jacobi).

FMPy 0.3 reads and validates SSP packages (``fmpy.ssp.ssd.read_ssd``), but its own
``fmpy.ssp.simulation.simulate_ssp`` applies neither the connections' ``LinearTransformation`` nor
the components' parameter bindings: a package whose connections scale and shift (a piston's
``F = -A (p - p_ambient)``) runs wrong there. This script is the small master that runs such a
package with FMPy's FMU API, doing what libcosim's fixed-step algorithm does:

1. every component: instantiate, ``fmi2SetupExperiment(start, stop)``,
   ``fmi2EnterInitializationMode``, its parameter set; then the connections carry the outputs to
   the inputs (``input = factor * output + offset``), as many passes as there are components, and
   ``fmi2ExitInitializationMode``;
2. every step ``t_n = start + n H``: all components ``doStep(t_n, H)`` from the inputs of
   ``t_n``, then the connections carry the new outputs.

It imports nothing of the project (copy it next to your package). Usage::

    python tools/run_ssp_with_fmpy.py system.ssp                     # step and stop from the package
    python tools/run_ssp_with_fmpy.py system.ssp --stop 2e-3 -o history.csv

The CSV has a ``time`` column and one column per connector (``component.connector``).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import read_ssd
from lxml import etree

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "fsi": "urn:fsi-fmi:ssp:scene:1",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}


def connections(ssd_root):
    """``[(start, end, factor, offset)]`` with ``start``/``end`` = (component, connector)."""
    out = []
    for c in ssd_root.iterfind(".//ssd:Connections/ssd:Connection", NS):
        t = c.find("ssc:LinearTransformation", NS)  # fmpy's reader looks for it in the wrong namespace
        factor, offset = (float(t.get("factor", 1.0)), float(t.get("offset", 0.0))) if t is not None else (1.0, 0.0)
        out.append(
            (
                (c.get("startElement"), c.get("startConnector")),
                (c.get("endElement"), c.get("endConnector")),
                factor,
                offset,
            )
        )
    return out


def experiment(ssd_root):
    """(start, stop, step) from ssd:DefaultExperiment and its step annotations (None when not given)."""
    element = ssd_root.find("ssd:DefaultExperiment", NS)
    if element is None:
        return 0.0, None, None
    step = element.find(".//fsi:CouplingStep", NS)
    osp = element.find(".//osp:FixedStepAlgorithm", NS)
    value = step.get("value") if step is not None else osp.get("baseStepSize") if osp is not None else None
    stop = element.get("stopTime")
    return (
        float(element.get("startTime", 0.0)),
        float(stop) if stop is not None else None,
        float(value) if value is not None else None,
    )


class Component:
    def __init__(self, element, folder, start, stop):
        self.name = element.name
        path = str(folder / element.source)
        md = read_model_description(path)
        self.variables = {v.name: v for v in md.modelVariables}
        unzipped = folder / f"{self.name}.unzipped"
        with zipfile.ZipFile(path) as fmu:
            fmu.extractall(unzipped)
        self.slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(unzipped),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=start, stopTime=stop)
        self.slave.enterInitializationMode()
        for binding in element.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    self.set(p.name, p.value)

    def set(self, name, value):
        var = self.variables[name]
        vr = [var.valueReference]
        if var.type == "Real":
            self.slave.setReal(vr, [float(value)])
        elif var.type in ("Integer", "Enumeration"):
            self.slave.setInteger(vr, [int(value)])
        elif var.type == "Boolean":
            self.slave.setBoolean(vr, [value in (True, "true", "1")])
        else:
            self.slave.setString(vr, [str(value)])

    def get(self, name):
        return self.slave.getReal([self.variables[name].valueReference])[0]


def simulate(package, stop=None, step=None):
    """Run ``package``; return (times, {"component.connector": values}) of every connected connector:
    after each step, its outputs and the inputs it was given (as libcosim's observers report them)."""
    ssd = read_ssd(str(package))  # validates the description and the parameter sets
    with zipfile.ZipFile(package) as archive:
        root = etree.fromstring(archive.read("SystemStructure.ssd"))
        folder = Path(tempfile.mkdtemp(prefix="ssp-fmpy-"))
        archive.extractall(folder)
    start, default_stop, default_step = experiment(root)
    stop, step = stop if stop is not None else default_stop, step if step is not None else default_step
    links = connections(root)
    components = {}
    try:
        for element in ssd.system.elements:
            components[element.name] = Component(element, folder, start, stop)

        def transfer():
            for (a, out), (b, into), factor, offset in links:
                components[b].set(into, factor * components[a].get(out) + offset)

        for _ in components:
            transfer()
        for component in components.values():
            component.slave.exitInitializationMode()
        transfer()  # the outputs of the start time, as they are after initialization
        names = sorted({f"{c}.{v}" for link in links for c, v in link[:2]})
        n_steps = round((stop - start) / step)
        times, rows = [], []
        for n in range(n_steps):
            for component in components.values():
                component.slave.doStep(currentCommunicationPoint=start + n * step, communicationStepSize=step)
            times.append(start + (n + 1) * step)  # the outputs at t_n+1, the inputs the step used (as libcosim)
            rows.append([components[name.split(".")[0]].get(name.split(".", 1)[1]) for name in names])
            transfer()
        for component in components.values():
            component.slave.terminate()
        return np.array(times), dict(zip(names, np.array(rows).T))
    finally:
        for component in components.values():
            component.slave.freeInstance()
        shutil.rmtree(folder, ignore_errors=True)


def write_history(times, series, output=None):
    """The history as CSV (``time`` and a column per connector), or its last row printed."""
    if output:
        names = list(series)
        np.savetxt(
            output,
            np.column_stack([times] + [series[n] for n in names]),
            delimiter=",",
            header=",".join(["time"] + names),
            comments="",
        )
        print(output)
    else:
        print(f"t = {times[-1]:.9g} s: " + ", ".join(f"{n} = {v[-1]:.9g}" for n, v in series.items()))


def command_line(simulate, description, argv=None):
    """``simulate`` as a command: the package, ``--stop``, ``--step``, ``-o`` (CSV)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("package", help="the .ssp package")
    parser.add_argument("--stop", type=float, help="stop time (default: the package's stopTime)")
    parser.add_argument("--step", type=float, help="communication step (default: the package's)")
    parser.add_argument("-o", "--output", help="CSV file of the connectors' history (default: print the last row)")
    args = parser.parse_args(argv)
    write_history(*simulate(args.package, args.stop, args.step), args.output)


if __name__ == "__main__":
    command_line(simulate, __doc__.split("\n\n")[0])
