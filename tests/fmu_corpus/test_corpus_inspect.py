"""cosim inspect on the corpus: what a user maps roles from, for FMUs the master runs and for those
it refuses (which it describes too, saying why it cannot run them); every corpus FMU passes
fmpy's validation."""

import pytest
from build_corpus import CORPUS
from fmpy.validation import validate_fmu

from cosim.cli import main


def inspect(capsys, path) -> str:
    assert main(["inspect", str(path)]) == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_every_corpus_fmu_is_valid_and_described(corpus, capsys, name):
    assert validate_fmu(str(corpus[name])) == []
    text = inspect(capsys, corpus[name])
    assert f"  description: {CORPUS[name].behaves}" in text
    for variable in CORPUS[name].names.values():
        assert f"\n    {variable} " in text


def test_inspect_shows_units_ranges_derivatives_platforms_and_the_default_experiment(corpus, capsys):
    msl = inspect(capsys, corpus["msl_mass"])
    assert "FMI 2.0 co-simulation" in msl and "runs here: yes" in msl
    assert "    mass1.m   parameter  fixed        Real  kg     0.5" in msl
    assert "    damper.d  parameter  fixed        Real  N.s/m  0.01" in msl
    assert "maxOutputDerivativeOrder                 0" in msl
    om = inspect(capsys, corpus["om_oscillator"])
    assert "default experiment: start 0  stop 1  step 0.002  tolerance 1e-06" in om
    assert "log categories: logEvents, " in om and "logFmi2Call" in om
    me = inspect(capsys, corpus["me_oscillator"])
    assert "FMI 2.0 model exchange" in me and "capabilities (declared): none (no <CoSimulation> element)" in me
    assert "runs here: no: me_oscillator.fmu: Model Exchange only" in me
    rows = {line.split()[0]: line.split() for line in me.splitlines()[-7:]}
    assert rows["v"][-1] == "x" and rows["a"][-1] == "v"  # the derivative each declares
    win = inspect(capsys, corpus["win64_only"])
    assert "platforms: darwin64, win64 (this machine loads binaries/linux64)" in win
    assert "runs here: no: win64_only.fmu: binaries for darwin64, win64 only" in win
