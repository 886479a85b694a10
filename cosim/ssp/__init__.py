"""SSP 1.0 (System Structure and Parameterization): a scene as a package other masters run.

- :mod:`.model` — a system of FMU components as plain values (:class:`SystemStructure`);
- :mod:`.read` — :func:`read_package`: an ``.ssp`` archive, an ``.ssd`` file or a folder, with
  every problem refused before anything runs; :mod:`.check` — the system against its FMUs;
- :mod:`.write` — :func:`write_package`, validated against the SSP schemas fmpy ships;
- :mod:`.export` — :func:`export_plan`: a run plan's scene as a package (``cosim export-ssp``);
- :mod:`.annotation` — the project's annotations: the parts of the components, the coupling step,
  the scenario keys SSP does not state.

The scene a package describes is built by :mod:`cosim.scenario.package` (``cosim run x.ssp``).
The how-to is ``docs/howto/ssp.md``.
"""

from .annotation import SceneAnnotation
from .check import read_fmus
from .export import export_plan, system_of_plan
from .model import Component, Connection, Connector, Experiment, Parameter, SystemStructure
from .read import is_package_path, read_package
from .write import write_package

__all__ = [
    "Component",
    "Connection",
    "Connector",
    "Experiment",
    "Parameter",
    "SceneAnnotation",
    "SystemStructure",
    "export_plan",
    "is_package_path",
    "read_fmus",
    "read_package",
    "system_of_plan",
    "write_package",
]
