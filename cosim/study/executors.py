"""Where study runs execute: local processes, or an existing Dask distributed cluster.

Both give the same interface, :meth:`submit` jobs then iterate :meth:`completed` as
``(payload, outcome, exception)`` in completion order, and :attr:`concurrency` — how many runs may
execute at the same time, recorded with every timing (on a 2-core machine, two concurrent runs
distort each other's wall time).

- :class:`LocalExecutor`: ``concurrent.futures.ProcessPoolExecutor`` with ``max_tasks_per_child=1``:
  every run in a fresh process, since an FMU's binary holds process-wide state. The processes are
  forked from a ``forkserver`` that has imported the master, numpy, h5py, fmpy and the fluid
  package but loaded no FMU (a run then starts in ~0.1 s instead of ~1.5 s for a ``spawn``-ed
  interpreter); ``spawn`` where there is no forkserver (Windows).
- :class:`DaskExecutor`: a ``distributed.Client`` connected to a scheduler address; each task runs
  its job in a fresh process on the worker, forked from a run server the worker keeps
  (:func:`cosim.study.worker.execute_isolated`). The workers need the project installed and the
  FMUs' sources; results come back as bytes, so no shared folder is needed.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import multiprocessing.context
import os
import sys
from typing import TYPE_CHECKING, Any, Iterator

from .. import interrupts
from ..errors import CosimError

if TYPE_CHECKING:  # an optional dependency (the `dask` extra)
    from distributed import Future

#: a job's payload (:func:`cosim.study.worker.job_payload`), or its outcome (:func:`cosim.study.worker.execute_job`)
Job = dict[str, Any]
#: a finished job: ``(payload, outcome, None)``, or ``(payload, None, the exception it raised)``
Completion = tuple[Job, Job | None, BaseException | None]

#: imported once by the forkserver and by the Dask workers' run servers; none of them loads an FMU
PRELOAD = ["cosim.study.worker", "cosim.master", "numpy", "h5py", "fmpy", "fluid"]


def _fresh_process_context() -> multiprocessing.context.BaseContext:
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(PRELOAD)
        return context
    return multiprocessing.get_context("spawn")


def _process_pool(jobs: int) -> cf.ProcessPoolExecutor:
    """``jobs`` worker processes, each of which runs one job and exits."""
    if sys.version_info < (3, 11):  # ProcessPoolExecutor(max_tasks_per_child=...) is new in 3.11
        raise CosimError(
            f"local study runs need Python >= 3.11 (a fresh process for every run), this is "
            f"{sys.version.split()[0]}; allowed: Python >= 3.11, or --scheduler (a Dask cluster)"
        )
    from .worker import hold_signals

    return cf.ProcessPoolExecutor(
        max_workers=jobs, mp_context=_fresh_process_context(), max_tasks_per_child=1, initializer=hold_signals
    )


class LocalExecutor:
    """``jobs`` runs at a time, each in a fresh spawned process."""

    def __init__(self, jobs: int = 1) -> None:
        if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
            raise CosimError(f"-j/--jobs = {jobs!r}: allowed: an integer >= 1")
        self.jobs = jobs
        self.concurrency = jobs
        self.where = f"{jobs} local process{'es' if jobs > 1 else ''} at a time"
        self._pool = _process_pool(jobs)
        self._futures: dict[cf.Future[Job], Job] = {}

    def submit(self, payload: Job) -> None:
        from .worker import execute_job

        self._futures[self._pool.submit(execute_job, payload)] = payload

    def completed(self) -> Iterator[Completion]:
        for future in cf.as_completed(list(self._futures)):
            payload = self._futures.pop(future)
            exc = future.exception()
            yield payload, (None if exc else future.result()), exc

    def close(self, cancel: bool = False) -> None:
        """Wait for the pool to end; with ``cancel``, drop queued jobs and stop the running ones.

        A running job gets SIGTERM: its master stops at the next step and closes its file and FMUs
        (:mod:`cosim.interrupts`), and the worker reports the interruption and exits; a worker
        sending a result finishes sending it first (:func:`~cosim.study.worker.hold_signals`: a
        message cut short would block the pool's result reader for ever). A second Ctrl-C or
        SIGTERM meanwhile is held back: interrupting this would leave the workers orphaned.
        """
        with interrupts.deferred(deliver=False):
            if cancel:
                for future in self._futures:
                    future.cancel()
                # running jobs: their processes are ours; stop them rather than wait for them
                for process in list(getattr(self._pool, "_processes", {}).values()):
                    if process.is_alive():
                        process.terminate()
            self._pool.shutdown(wait=True, cancel_futures=cancel)


class DaskExecutor:
    """Runs on the Dask cluster whose scheduler is at ``address`` (e.g. ``tcp://10.0.0.5:8786``)."""

    def __init__(self, address: str, timeout: float = 30.0) -> None:
        try:
            from distributed import Client
        except ImportError as exc:
            raise CosimError("--scheduler needs Dask distributed: pip install 'fsi-fmi[dask]'") from exc
        try:
            self.client = Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise CosimError(
                f"--scheduler {address!r}: cannot connect to a Dask scheduler there ({exc}); "
                "allowed: the address of a running scheduler, e.g. tcp://host:8786"
            ) from exc
        threads = self.client.nthreads()
        self.concurrency = max(1, sum(threads.values()))
        self.where = f"the Dask cluster at {address} ({len(threads)} workers, {self.concurrency} threads)"
        self._futures: dict[Future, Job] = {}

    def submit(self, payload: Job) -> None:
        from .worker import execute_isolated

        future = self.client.submit(
            execute_isolated, payload, key=f"cosim-study-{payload['key'][:16]}-{os.getpid()}", pure=False
        )
        self._futures[future] = payload

    def completed(self) -> Iterator[Completion]:
        from distributed import as_completed

        for future in as_completed(list(self._futures), loop=self.client.loop):
            payload = self._futures.pop(future)
            if future.status == "error":
                yield payload, None, future.exception()
            else:
                yield payload, future.result(), None

    def close(self, cancel: bool = False) -> None:
        if cancel and self._futures:
            self.client.cancel(list(self._futures))
        self.client.close()


def make_executor(jobs: int = 1, scheduler: str | None = None) -> LocalExecutor | DaskExecutor:
    return DaskExecutor(scheduler) if scheduler else LocalExecutor(jobs)
