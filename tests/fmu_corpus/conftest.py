"""The corpus of foreign-behaving FMUs, built once per test session into a temporary folder."""

import pytest
from build_corpus import build_corpus


@pytest.fixture(scope="session")
def corpus(tmp_path_factory):
    """``{name: path}`` of every FMU of :data:`build_corpus.CORPUS`."""
    return build_corpus(tmp_path_factory.mktemp("fmu_corpus"))


@pytest.fixture(scope="session")
def project_fmus():
    """The project's FMUs (built on first use by fmus.build.ensure_fmu)."""
    from pathlib import Path

    from fmus.build import ensure_fmu

    return {name: Path(ensure_fmu(name)) for name in ("fsi_fluid", "fsi_structure", "c_structure")}
