"""Fixtures: the project's FMUs (built on first use by fmus.build.ensure_fmu)."""

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def project_fmus():
    from fmus.build import ensure_fmu

    return {name: Path(ensure_fmu(name)) for name in ("fsi_fluid", "fsi_structure", "c_structure")}
