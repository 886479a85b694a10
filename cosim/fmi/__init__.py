"""The fmpy adapter: the only package of the project that imports fmpy.

- :mod:`cosim.fmi.description` — :class:`FMU`: an FMI 2.0 or 3.0 co-simulation FMU read once
  (variables, units, declared capabilities under one set of names, log categories); an FMU the
  master cannot run (FMI 1.0, Model Exchange only, no binary for this platform) is refused there;
- :mod:`cosim.fmi.instance` — :class:`~cosim.fmi.instance.Instance`, what every instance offers
  (raw calls, counts, readable failures), with :mod:`cosim.fmi.fmi2` and :mod:`cosim.fmi.fmi3`
  for each version's calls and hot path;
- :mod:`cosim.fmi.logs` — the FMU's log: off by default, kept for error messages;
- :mod:`cosim.fmi.inspect` — :func:`describe_fmu` for ``cosim inspect``;
- :func:`ssp_schema_dir` — the SSP 1.0 XML schemas fmpy ships (``cosim.ssp`` validates with them).
"""

from __future__ import annotations

from pathlib import Path

import fmpy

from .description import CAPABILITIES, FMU, Variable
from .inspect import describe_fmu
from .logs import LogSettings

__all__ = ["CAPABILITIES", "FMU", "LogSettings", "Variable", "describe_fmu", "fmpy_version", "ssp_schema_dir"]


def fmpy_version() -> str:
    return fmpy.__version__


def ssp_schema_dir() -> Path:
    """The folder of the SSP 1.0 schemas fmpy ships (``SystemStructureDescription.xsd``, ...)."""
    return Path(fmpy.__file__).parent / "ssp" / "schema"
