"""After fmi2Fatal the master calls nothing more on that FMU (FMI 2.0), and the process survives.

The stand-in gas here is a plain pythonfmu FMU (no project shim): an exception in its ``do_step``
reaches pythonfmu, which reports fmi2Fatal having released its Python objects, and would release
them again in fmi2FreeInstance (a segfault at exit in most runs, measured 5 of 6 before the master
followed the rule). Each run is a fresh process, three times.
"""

import subprocess
import sys
import textwrap

import h5py
import pytest
from cosim_testing import HERE

SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, {here!r})
    from cosim.errors import FMUCallError
    from cosim.master import run
    from cosim_testing import seed
    gas, oscillator, out = sys.argv[1:4]
    scenario = seed("end_time=0.002", f"structure.fmu={{oscillator}}", "structure.input_hold=linear",
                    "structure.variables={{force: force, displacement: displacement, velocity: velocity, "
                    "acceleration: acceleration}}",
                    "structure.parameters={{mass: 0.5, damping: 0.01, stiffness: 1.0e5}}", "output.snapshot_times=[]")
    try:
        run(scenario, out, overwrite=True, progress=False, fluid_fmu=gas,
            extra_parameters={{"fluid": {{"raise_at": 1e-3}}}})
    except FMUCallError as exc:
        print("failed:", str(exc).splitlines()[0])
    import gc
    gc.collect()
    print("end of script")
""")


# the crash came in 5 of 6 runs: one attempt in the fast subset, three in the whole suite
@pytest.mark.parametrize("attempt", [0, *(pytest.param(k, marks=pytest.mark.slow) for k in (1, 2))])
def test_a_fatal_fmu_is_abandoned_not_freed(standins, tmp_path, attempt):
    script = tmp_path / "run.py"
    script.write_text(SCRIPT.format(here=str(HERE)))
    out = tmp_path / "run.h5"
    proc = subprocess.run(
        [
            sys.executable,
            "-X",
            "faulthandler",
            str(script),
            str(standins["gas"]),
            str(standins["oscillator"]),
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "failed: FMU 'fluid': fmi2DoStep returned fmi2Fatal at t = 0.001 s" in proc.stdout
    assert "end of script" in proc.stdout
    with h5py.File(out, "r") as f:
        assert not f.attrs["complete"] and "fmi2Fatal" in f.attrs["reason"]
        assert f["interface/time"][-1] == pytest.approx(1e-3)
