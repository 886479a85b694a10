"""One study run, executed where the executor puts it (a fresh local process, or a Dask worker).

:func:`execute_job` runs one resolved scenario through the master ``repeats`` times and returns
the run's own measurements and the bytes of its results file, so the client — not the worker —
writes the cache (a Dask worker on another machine needs no shared folder).

Timing: the wall time of a repeat is ``time.perf_counter`` around :func:`cosim.master.run`, its
CPU time ``time.process_time`` around the same call (every thread of the process). With
``warmup`` a one-step run of the same scenario goes first, untimed, so that the one-off costs of a
fresh process (loading the FMU binaries, numba's compiled kernels from its disk cache) are not
charged to the first repeat.

``python -m cosim.study.worker JOB.json OUT_DIR`` runs one job in a process of its own. Dask
tasks run every job in a process of its own too (:func:`execute_isolated`), because a Dask worker
is a long-lived process that may run several tasks, and an FMU's binary holds process-wide state:
they hand it to a run server (:func:`serve`), one per task slot of the worker, started once and
kept. It has imported the master, numpy, h5py, fmpy and the fluid
package (with its compiled kernels) but loaded no FMU, and forks a fresh child for every job: a
job starts in milliseconds instead of the ~1.5 s of a new interpreter. (Dask's workers are
daemonic processes, which Python's multiprocessing may not give children: hence a server of our
own, as the local executor's forkserver.)
"""

from __future__ import annotations

import importlib
import json
import os
import platform
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from pathlib import Path
from typing import Any, NoReturn, Sequence

import numpy as np

from .. import interrupts
from ..errors import CosimError
from ..scenario import Scenario
from .executors import Job
from .expand import RunSpec


def job_payload(run: RunSpec, repeats: int, warmup: bool) -> Job:
    """What a worker needs (JSON-serialisable): the resolved scenario, where it came from, timing."""
    scenario = run.scenario
    return {
        "key": run.key,
        "title": run.title,
        "scenario": scenario.mapping(),
        "source": scenario.source,
        "base_dir": str(scenario.base_dir),
        "repeats": 1 if run.role == "reference" else repeats,
        "warmup": warmup and run.role != "reference",
    }


#: a worker process's signals outside :func:`execute_job` (see :func:`hold_signals`)
_HELD = interrupts.Deferral()


def hold_signals() -> None:
    """Start of a local worker process: SIGINT and SIGTERM are only recorded, outside a job.

    The pool's result pipe is shared: a worker stopped while it sends its result (the results
    file's bytes) leaves a message cut short, and the pool's reader waits for its end for ever. So
    the worker is never stopped there; a signal held before a job starts stops the job at once.
    """
    for signum in interrupts.SIGNALS:
        signal.signal(signum, _HELD.record)


def execute_job(payload: Job) -> Job:
    """Run one job here; return its outcome (measurements, and the results file as ``results`` bytes).

    A :class:`~cosim.errors.CosimError` (divergence, an FMU failure, no convergence, a capability
    the FMU lacks) is a property of the run: it is returned as ``status = "failed"`` with the
    message, and the incomplete results file the master left. Anything else propagates: the
    client records it as a crash and does not cache it.
    """
    _HELD.check()
    with interrupts.stop_on_signals():  # SIGTERM (the study stopping its runs) raises: temp files go
        return _execute_job(payload)


def _execute_job(payload: Job) -> Job:
    from ..master import run as master_run
    from ..scenario import resolve_data

    # the resolved mapping resolves to itself: the worker checks and types it again, as any scenario
    scenario = resolve_data(payload["scenario"], (), payload["source"], Path(payload["base_dir"]))
    work = Path(tempfile.mkdtemp(prefix="cosim-study-run-"))
    outcome: Job = {
        "key": payload["key"],
        "title": payload["title"],
        "status": "ok",
        "error": "",
        "error_type": "",
        "wall_times_s": [],
        "cpu_times_s": [],
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "python": platform.python_version(),
        # what else ran on the machine: a run timed under load is slower than the same run alone
        "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan"),
    }
    try:
        if payload["warmup"]:
            start = time.perf_counter()
            outcome["warmup_error"] = _warm_up(scenario, work)
            outcome["warmup_s"] = time.perf_counter() - start
        out = work / "results.h5"
        for _ in range(payload["repeats"]):
            if out.exists():
                out.unlink()
            wall, cpu = time.perf_counter(), time.process_time()
            try:
                summary = master_run(scenario, output=out, overwrite=True, progress=False)
            except CosimError as exc:
                outcome.update(status="failed", error=str(exc), error_type=type(exc).__name__)
                break
            outcome["wall_times_s"].append(time.perf_counter() - wall)
            outcome["cpu_times_s"].append(time.process_time() - cpu)
        if out.exists():
            outcome.update(run_measurements(out))
            outcome["results"] = out.read_bytes()
        if outcome["wall_times_s"]:
            outcome["wall_time_s"] = statistics.median(outcome["wall_times_s"])
            outcome["cpu_time_s"] = statistics.median(outcome["cpu_times_s"])
        outcome["summary"] = summary.__dict__ if outcome["status"] == "ok" else None
        return outcome
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _warm_up(scenario: Scenario, work: Path) -> str:
    """One coupling step of the same scenario, untimed, its file discarded; returns its error, if any
    (the timed run then reports its own; the warm-up's is kept to show the timing paid the start-up)."""
    from ..master import run as master_run
    from ..scenario import resolve_data

    one_step = scenario.timing.time(1)
    try:
        short = resolve_data(
            scenario.mapping(),
            [f"end_time={one_step!r}", "output.snapshot_times=[]"],
            scenario.source,
            scenario.base_dir,
        )
        master_run(short, output=work / "warmup.h5", overwrite=True, progress=False)
    except CosimError as exc:
        return f"{type(exc).__name__}: {exc}"
    finally:
        (work / "warmup.h5").unlink(missing_ok=True)
    return ""


def run_measurements(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A run's own measurements from its results file: completion, FMU calls, iterations, energy."""
    from ..results import read_results

    data = read_results(path)
    attrs = data["attrs"]
    calls = json.loads(attrs.get("fmu_calls", "{}") or "{}")
    iterations = data.get("strategy/iterations")
    summary = json.loads(attrs.get("summary", "{}") or "{}")
    coupled = attrs.get("strategy") != "fluid_only"
    nan = float("nan")
    if iterations is not None and len(iterations):
        it_mean, it_max = float(np.mean(iterations)), float(np.max(iterations))
    else:  # an explicit strategy: one pass per step
        it_mean = it_max = 1.0 if coupled else float("nan")
    return {
        "complete": bool(attrs.get("complete", False)),
        "reason": attrs.get("reason", ""),
        "steps_done": int(attrs.get("steps_done", 0)),
        "steps_planned": int(attrs.get("steps_planned", 0)),
        "fmu_calls": calls,
        "fmu_calls_total": int(sum(sum(c.values()) for c in calls.values())),
        "fluid_do_steps": int(calls.get("fluid", {}).get("fmi2DoStep", 0)),
        "structure_do_steps": int(calls.get("structure", {}).get("fmi2DoStep", 0)),
        "iterations_mean": it_mean,
        "iterations_max": it_max,
        # a rigid tube has no interface: its zeros would read as a perfect coupling
        "interface_energy_J": float(summary.get("interface_energy_J", nan)) if coupled else nan,
        "fluid_work_J": float(summary.get("fluid_work_J", nan)) if coupled else nan,
        # an adaptive run's scale of the energy criterion (cosim.step_control)
        "work_exchanged_J": float(summary.get("extras", {}).get("step_control", {}).get("work_exchanged_J", nan)),
        "master_wall_time_s": float(attrs.get("wall_time_s", float("nan"))),
        # a finished run the guard warned about (cosim.guard.DivergenceGuard.final_warnings)
        "warnings": json.loads(attrs.get("warnings", "[]") or "[]"),
    }


class RunServer:
    """A run server process (:func:`serve`): it forks a child per job."""

    def __init__(self) -> None:  # -c, not -m: the package imports this module first (runpy would warn)
        self.process = subprocess.Popen(
            [sys.executable, "-c", "from cosim.study.worker import serve; serve()"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )

    def run(self, job_file: Path, out_dir: Path) -> int:
        """The exit status of the job's process; the job's output is in ``out_dir/stderr.txt``."""
        stdin, stdout = self.process.stdin, self.process.stdout
        assert stdin is not None and stdout is not None, "the server's stdin and stdout are pipes"
        stdin.write(f"{job_file}\t{out_dir}\n")
        stdin.flush()
        line = stdout.readline()
        if not line:
            raise BrokenPipeError(f"the run server exited with status {self.process.wait()}")
        return int(line)


_idle_servers: list[RunServer] = []
_servers_lock = threading.Lock()


def _run_in_own_process(job_file: Path, work: Path) -> int:
    """Run one job in a process of its own: a child of an idle run server (one is started when
    none is idle), or, without ``os.fork``, a new interpreter."""
    if not hasattr(os, "fork"):
        with open(work / "stderr.txt", "w") as log:
            return subprocess.run(
                [sys.executable, "-m", "cosim.study.worker", str(job_file), str(work)],
                stdout=log,
                stderr=subprocess.STDOUT,
            ).returncode
    with _servers_lock:
        server = _idle_servers.pop() if _idle_servers else None
    server = server or RunServer()
    try:
        status = server.run(job_file, work)
    except (BrokenPipeError, OSError):
        server = None  # it died: the next job starts a new one
        raise
    finally:
        if server is not None:
            with _servers_lock:
                _idle_servers.append(server)
    return status


def serve() -> int:
    """The run server: for each line ``JOB.json<TAB>OUT_DIR`` on stdin, fork a child that runs the job
    (:func:`main`, its output in ``OUT_DIR/stderr.txt``) and answer its exit status on stdout."""
    from .executors import PRELOAD

    for name in PRELOAD:  # inherited by every child; no FMU is loaded here
        importlib.import_module(name)
    for line in sys.stdin:
        job_file, out_dir = line.rstrip("\n").split("\t")
        pid = os.fork()
        if pid == 0:
            _run_child(job_file, out_dir)
        _, status = os.waitpid(pid, 0)
        sys.stdout.write(f"{os.waitstatus_to_exitcode(status)}\n")
        sys.stdout.flush()
    return 0


def _run_child(job_file: str, out_dir: str) -> NoReturn:
    status = 1
    try:
        log = os.open(os.path.join(out_dir, "stderr.txt"), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(log, 1)  # the server's stdout is its answer channel
        os.dup2(log, 2)
        status = main([job_file, out_dir])
    except BaseException:  # noqa: BLE001 - the child must end here, whatever happened
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)


def execute_isolated(payload: Job) -> Job:
    """:func:`execute_job` in a process of its own (used on Dask workers; module docstring)."""
    work = Path(tempfile.mkdtemp(prefix="cosim-study-job-"))
    try:
        (work / "job.json").write_text(json.dumps(payload))
        status = _run_in_own_process(work / "job.json", work)
        outcome_file = work / "outcome.json"
        if status != 0 or not outcome_file.is_file():
            log = work / "stderr.txt"
            tail = "\n".join(log.read_text().strip().splitlines()[-15:]) if log.is_file() else ""
            raise RuntimeError(
                f"the run process for {payload['title']!r} exited with status {status} "
                f"on {socket.gethostname()}:\n{tail}"
            )
        outcome = json.loads(outcome_file.read_text())
        results = work / "results.h5"
        if results.is_file():
            outcome["results"] = results.read_bytes()
        return outcome
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main(argv: Sequence[str] | None = None) -> int:
    job_file, out_dir = sys.argv[1:] if argv is None else argv
    payload = json.loads(Path(job_file).read_text())
    outcome = execute_job(payload)
    results = outcome.pop("results", None)
    if results is not None:
        Path(out_dir, "results.h5").write_bytes(results)
    Path(out_dir, "outcome.json").write_text(json.dumps(outcome))
    return 0


if __name__ == "__main__":
    sys.exit(main())
