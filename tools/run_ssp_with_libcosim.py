"""Run an SSP 1.0 package with libcosim (libcosimpy's SSP execution, fixed step) and record it.

libcosim reads the package as it stands: components, parameter sets, connections with their
linear transformations, and the step of its ``osp:FixedStepAlgorithm`` annotation (packages
written by ``cosim export-ssp`` carry it). After every step its last-value observer reports each
component's outputs and the inputs the step used. Needs ``run_ssp_with_fmpy.py`` next to it (the
package's experiment and connections are read the same way). Usage::

    python tools/run_ssp_with_libcosim.py system.ssp                  # prints the last values
    python tools/run_ssp_with_libcosim.py system.ssp --stop 2e-3 -o history.csv
"""

from __future__ import annotations

import zipfile

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from lxml import etree
from run_ssp_with_fmpy import command_line, connections, experiment

NANOSECONDS = 1e9  # libcosim counts time in integer nanoseconds


def simulate(package, stop=None, step=None):
    """Run ``package``; return (times, {"component.connector": values}) of every connected connector."""
    with zipfile.ZipFile(package) as archive:
        root = etree.fromstring(archive.read("SystemStructure.ssd"))
    start, default_stop, default_step = experiment(root)
    stop, step = stop if stop is not None else default_stop, step if step is not None else default_step
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(package), round(step * NANOSECONDS))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    refs = {name: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for name, i in index.items()}
    names = sorted({f"{c}.{v}" for link in connections(root) for c, v in link[:2]})
    wanted = [(index[name.split(".")[0]], refs[name.split(".")[0]][name.split(".", 1)[1]]) for name in names]
    times, rows = [], []
    for n in range(round((stop - start) / step)):
        if not execution.step(1):
            raise RuntimeError(f"libcosim: step {n + 1} failed (its log names the FMU and the call)")
        times.append(start + (n + 1) * step)
        rows.append([observer.last_real_values(slave, [ref])[0] for slave, ref in wanted])
    return np.array(times), dict(zip(names, np.array(rows).T))


if __name__ == "__main__":
    command_line(simulate, __doc__.split("\n\n")[0])
