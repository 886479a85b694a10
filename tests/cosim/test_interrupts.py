"""SIGINT and SIGTERM at random moments of a run with the real FMUs: a clean stop every time.

Another process sends the signal to this one, as a terminal's Ctrl-C or a scheduler's SIGTERM
reaches it: the C handler marks it and the Python handler runs at the next bytecode of the main
thread, inside the fluid FMU's ``doStep`` whenever the FMU is running then. Each run must
end with :class:`Interrupted` (or finish, when the signal comes after its last step), a valid file
saying why and when, both FMUs terminated and freed, the snapshot merged, and no temporary file
left. Where each signal landed is recorded by the master (``interrupt_landed_in``); the test
requires some inside the fluid's ``doStep``. ``benchmarks/cosim/interrupt_stress.py`` does the
same with 100 ``cosim run`` processes.
"""

import json
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time

import pytest
from cosim_testing import ROOT, SEED, seed

from cosim.interrupts import Interrupted
from cosim.master import run
from cosim.results import read_results

H, END, SNAPSHOT = 1e-5, 2.5e-3, 0.743e-3
REASON = re.compile(r"interrupted \((SIGINT|SIGTERM)\) at t = (\S+) s after (\d+) steps")


@pytest.fixture
def private_tmp(tmp_path, monkeypatch):
    """A temporary folder of its own: what a run leaves behind is visible."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


@pytest.fixture
def late_signals():
    """Signals that arrive after a run ended are recorded here, not let loose on pytest."""
    received = []
    previous = {
        s: signal.signal(s, lambda signum, frame: received.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)
    }
    yield received
    for signum, handler in previous.items():
        signal.signal(signum, handler)


def signalled_run(scenario, out, delay, signum):
    # from another process, as a terminal or a scheduler does: a thread of ours that runs Python
    # while the signal is pending can delay its handling in CPython until the next GIL hand-over
    sender = subprocess.Popen(
        ["/bin/sh", "-c", f"sleep {delay:.4f}; kill -s {signal.Signals(signum).name[3:]} {os.getpid()}"]
    )
    try:
        run(scenario, out, overwrite=True, progress=False)
        return None
    except Interrupted as exc:
        return exc
    finally:
        sender.kill()
        sender.wait()


def check_interrupted_file(out, signum):
    res = read_results(out)  # every dataset readable
    attrs = res["attrs"]
    assert not attrs["complete"]
    match = REASON.fullmatch(attrs["reason"])
    assert match, attrs["reason"]
    name, t, steps = match.group(1), float(match.group(2)), int(match.group(3))
    assert name == signal.Signals(signum).name
    assert t == pytest.approx(steps * H, abs=1e-15)
    if steps:
        assert res["interface/time"].size == steps + 1 and res["interface/time"][-1] == pytest.approx(t)
    if t >= SNAPSHOT:
        assert list(res["fluid/time"]) == [SNAPSHOT]
    calls = json.loads(attrs["fmu_calls"])
    for label, counts in calls.items():
        assert counts.get("fmi2FreeInstance") == 1, label
        if counts.get("fmi2ExitInitializationMode"):
            assert counts.get("fmi2Terminate") == 1, label
    return attrs.get("interrupt_landed_in", "")


@pytest.mark.slow
def test_random_interrupts_stop_every_run_cleanly(tmp_path, private_tmp, late_signals):
    scenario = seed(f"end_time={END}", f"output.snapshot_times=[{SNAPSHOT}]")
    run(scenario, tmp_path / "full.h5", overwrite=True, progress=False)  # loads what a process loads once
    start = time.perf_counter()
    run(scenario, tmp_path / "full.h5", overwrite=True, progress=False)  # the timings of one run
    total = time.perf_counter() - start
    loop = read_results(tmp_path / "full.h5")["attrs"]["wall_time_s"]
    rng = random.Random(11)
    # half anywhere in the run, half while it steps (where the fluid's doStep takes most of the time)
    delays = [rng.uniform(0.0, total) for _ in range(6)] + [rng.uniform(total - loop, total) for _ in range(6)]
    landed = []
    for k, delay in enumerate(delays):
        signum = (signal.SIGINT, signal.SIGTERM)[k % 2]
        out = tmp_path / f"run{k}.h5"
        exc = signalled_run(scenario, out, delay, signum)
        assert list(private_tmp.iterdir()) == [], f"run {k} left temporary files"
        if exc is None:  # the signal came after the last step: the run is whole
            assert read_results(out)["attrs"]["complete"]
            landed.append("after the run")
            continue
        assert exc.signum == signum
        landed.append(check_interrupted_file(out, signum))
    inside = [where for where in landed if "fluid_fmu.py:do_step" in where]
    assert len(inside) >= 2, landed


def cli_run(tmp_path, *args, signum):
    """``cosim run`` in a fresh process, sent ``signum`` once its results file exists."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = tmp_path / "run.h5"
    env = dict(os.environ, TMPDIR=str(tmp))
    # a shell may start background jobs with SIGINT ignored: give the child the default disposition
    proc = subprocess.Popen(
        [sys.executable, "-m", "cosim.cli", "run", str(SEED), "-o", str(out), "-q", *args],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60
    partial = out.with_name(out.name + ".partial")  # the run writes here until it ends
    while not partial.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.3)  # into the steps
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err, out, tmp


@pytest.mark.slow
@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_the_cli_exits_128_plus_the_signal(tmp_path, signum, status):
    code, err, out, tmp = cli_run(tmp_path, "--set", "end_time=0.02", signum=signum)
    name = signal.Signals(signum).name
    assert code == status, err
    assert err.strip().splitlines()[-1] == f"cosim run: interrupted ({name})"
    assert "Traceback" not in err and "Fatal" not in err
    check_interrupted_file(out, signum)
    assert list(tmp.iterdir()) == []
