"""Fixtures: stand-in FMUs built with pythonfmu once per session, the project's FMUs, scenarios."""

from pathlib import Path

import pytest
from cosim_testing import SOURCES


def _build(script, out_dir, **options):
    return _build_path(SOURCES / script, out_dir, **options)


def _build_path(path, out_dir, **options):
    from pythonfmu.builder import FmuBuilder

    return Path(FmuBuilder.build_FMU(path, dest=out_dir, **options))


@pytest.fixture(scope="session")
def standins(tmp_path_factory):
    """``{"gas", "gas_endpoints", "oscillator", "oscillator_nostate"}``: acoustic gas FMUs (with and
    without the output mean_wall_pressure) and exact oscillator FMUs."""
    out = tmp_path_factory.mktemp("standin_fmus")
    gas = _build("acoustic_gas.py", out, canGetAndSetFMUstate=True)
    # the same gas without the output mean_wall_pressure: a fluid FMU that reports only end values
    source = (SOURCES / "acoustic_gas.py").read_text()
    endpoints = out / "sources" / "acoustic_gas_endpoints.py"
    endpoints.parent.mkdir()
    text = source.replace('"wall_work", "mean_wall_pressure")', '"wall_work")')
    text = text.replace("class acoustic_gas(", "class acoustic_gas_endpoints(")
    assert 'OUTPUTS = ("wall_pressure", "wall_work")' in text and "class acoustic_gas_endpoints(" in text
    endpoints.write_text(text)
    gas_endpoints = _build_path(endpoints, out, canGetAndSetFMUstate=True)
    osc = _build("exact_oscillator.py", out, canGetAndSetFMUstate=True)
    plain = out / "plain"
    plain.mkdir()
    nostate = _build("exact_oscillator.py", plain)
    return {"gas": gas, "gas_endpoints": gas_endpoints, "oscillator": osc, "oscillator_nostate": nostate}


@pytest.fixture(scope="session")
def project_fmus():
    """The project's FMUs (built on first use by fmus.build.ensure_fmu)."""
    from fmus.build import ensure_fmu

    return {name: Path(ensure_fmu(name)) for name in ("fsi_fluid", "fsi_structure", "c_structure")}
