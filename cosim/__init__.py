"""The co-simulation master: scenario files, coupling strategies, FMI adapter, results, CLI.

Only :mod:`cosim.fmi` imports fmpy. The run itself talks to FMUs, never to ``fluid``/``structure``
directly; the exact Riemann solver is used by plots and studies as a reference only.
"""

from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("fsi-fmi")
except _metadata.PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"
