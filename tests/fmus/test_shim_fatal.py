"""The shim after pythonfmu's own fmi2Fatal: no call reaches pythonfmu again, freeing is safe.

pythonfmu 0.7 releases the Python instance, class and log queue when an exception reaches it and
releases them again in fmi2FreeInstance; the log queue is then freed while the instance still
points to it (a segfault at exit, or heap corruption). The driver below behaves like a master that
ignores FMI 2.0's "no further call after fmi2Fatal": it steps on, reads, terminates and frees.
Without the shim this crashes every time (measured 3 of 3, exit -11); with it the process ends
normally. Each case runs in a fresh process, three times.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from fmus.archive import read_zip, write_reproducible_zip
from fmus.build import install_shim

SOURCE = Path(__file__).resolve().parents[1] / "cosim" / "fmu_sources" / "acoustic_gas.py"

DRIVER = textwrap.dedent("""
    import gc, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    path = sys.argv[1]
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), instanceName="gas",
                    modelIdentifier=md.coSimulation.modelIdentifier)
    fmu.instantiate(loggingOn=True)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setReal([vr["raise_at"]], [2e-5])
    fmu.exitInitializationMode()
    statuses = []
    for call in [lambda n=n: fmu.doStep(n * 1e-5, 1e-5) for n in range(4)] + [
            lambda: fmu.getReal([vr["wall_pressure"]]), fmu.terminate]:
        try:
            call()
            statuses.append("ok")
        except Exception as exc:
            statuses.append(str(exc).split("status")[-1].split()[0])
    fmu.freeInstance()
    gc.collect()
    print("statuses", " ".join(statuses))
""")


@pytest.fixture(scope="module")
def raising_fmu(tmp_path_factory):
    """The acoustic gas stand-in (``raise_at``: do_step raises) behind the project's shim."""
    from pythonfmu.builder import FmuBuilder

    out = tmp_path_factory.mktemp("raising")
    built = Path(FmuBuilder.build_FMU(SOURCE, dest=out / "plain"))
    return write_reproducible_zip(out / "acoustic_gas.fmu", install_shim(read_zip(built), "acoustic_gas"))


@pytest.mark.parametrize("attempt", range(3))
def test_calls_after_pythonfmus_fatal_are_refused_and_freeing_is_safe(raising_fmu, tmp_path, attempt):
    (tmp_path / "driver.py").write_text(DRIVER)
    proc = subprocess.run(
        [sys.executable, "-X", "faulthandler", str(tmp_path / "driver.py"), str(raising_fmu)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    # two good steps, the one that raises, then every call refused by the shim with fmi2Fatal
    assert "statuses ok ok 4 4 4 4" in proc.stdout, proc.stdout + proc.stderr[-2000:]
    assert "no further calls are possible" in proc.stdout + proc.stderr
