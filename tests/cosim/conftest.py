"""Fixtures: stand-in FMUs built with pythonfmu once per session, the project's FMUs, scenarios."""

from pathlib import Path

import pytest
from cosim_testing import SOURCES


def _build(script, out_dir, **options):
    from pythonfmu.builder import FmuBuilder

    return Path(FmuBuilder.build_FMU(SOURCES / script, dest=out_dir, **options))


@pytest.fixture(scope="session")
def standins(tmp_path_factory):
    """``{"gas", "oscillator", "oscillator_nostate"}``: acoustic gas and exact oscillator FMUs."""
    out = tmp_path_factory.mktemp("standin_fmus")
    gas = _build("acoustic_gas.py", out, canGetAndSetFMUstate=True)
    osc = _build("exact_oscillator.py", out, canGetAndSetFMUstate=True)
    plain = out / "plain"
    plain.mkdir()
    nostate = _build("exact_oscillator.py", plain)
    return {"gas": gas, "oscillator": osc, "oscillator_nostate": nostate}


@pytest.fixture(scope="session")
def project_fmus():
    """The project's FMUs (built on first use by fmus.build.ensure_fmu)."""
    from fmus.build import ensure_fmu

    return {name: Path(ensure_fmu(name)) for name in ("fsi_fluid", "fsi_structure", "c_structure")}
