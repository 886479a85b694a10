"""cosim.fmi leaves the host's import path as it found it."""

import sys

from cosim.fmi import FMU
from fmus.build import ensure_fmu


def test_instantiating_a_pythonfmu_fmu_leaves_sys_path_unchanged():
    before = list(sys.path)
    fmu = FMU(ensure_fmu("fsi_structure"))
    instance = fmu.instantiate("import_path_probe")
    try:
        assert sys.path == before, "pythonfmu's resources folder must not stay on sys.path"
    finally:
        instance.free()
        fmu.close()
