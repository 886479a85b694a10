"""The solvers as FMI co-simulation FMUs, and their build.

- ``fsi_structure`` (:mod:`fmus.structure_fmu`): :mod:`structure` (HHT-α) behind pythonfmu;
- ``fsi_fluid`` (:mod:`fmus.fluid_fmu`): :mod:`fluid` (SPH) behind pythonfmu;
- ``c_structure`` (``fmus/c_structure/fmi2.c`` over ``model.h``): a spring–mass–damper written
  in C against the FMI 2.0 headers, standing in for an FMU exported by another tool;
- ``c_structure3`` (``fmus/c_structure/fmi3.c`` over the same ``model.h``): that model as an
  FMI 3.0 FMU.

Interfaces and capabilities are tables in :mod:`fmus.specs`; :func:`ensure_fmu` returns an
up-to-date FMU, building it when its sources changed.
"""

from .build import FMU_NAMES, build_all, default_build_dir, ensure_fmu
from .specs import SPECS

__all__ = ["FMU_NAMES", "SPECS", "build_all", "default_build_dir", "ensure_fmu"]
