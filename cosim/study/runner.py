"""Running a study: check the reference, skip cached runs, execute the rest, write table and plots.

:func:`run_study` is what ``cosim study`` calls. A failed run is recorded with its error and the
study goes on; a finished run is cached at once (:mod:`cosim.study.cache`), so Ctrl-C or a killed
process loses only the runs under way, and an unchanged study executes nothing.

Timing: by default runs execute one at a time (``jobs=1``), so wall times are not distorted by
each other. With more at a time on this kind of machine (2 cores) they are: a warning says so and
the table records, for every run, how many runs the executor ran at once (``concurrency``).
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path
from typing import Callable

from ..errors import ScenarioError
from . import output
from .cache import RunCache, code_fingerprint
from .executors import make_executor
from .expand import RunSpec, Study
from .reference import exact_reference_for
from .report import Outcome, StudyReport, build_report
from .worker import job_payload


def default_out_dir(study: Study) -> Path:
    """``<study file folder>/results/<study name>`` (``results/`` is git-ignored)."""
    return study.path.parent / "results" / study.name


def default_cache_dir(study: Study, out_dir: str | os.PathLike[str] | None = None) -> Path:
    """Shared by the studies of one folder (a run two studies share runs once), or ``OUTDIR/cache``."""
    return Path(out_dir) / "cache" if out_dir is not None else study.path.parent / "results" / "cache"


def check_reference(study: Study) -> None:
    """Refuse, before anything runs, a reference that does not apply (every run checked)."""
    if not study.data["reference"].get("exact"):
        return
    problems: list[str] = []
    for run in study.runs:
        try:
            exact_reference_for(run.scenario, f"the run {run.title}")
        except ScenarioError as exc:
            problems.extend(exc.problems)
    if problems:
        raise ScenarioError(problems, str(study.path))


def plan_runs(
    study: Study,
    cache: RunCache,
    retry_failed: bool = False,
    rerun_stale: bool = False,
    fingerprint: str | None = None,
) -> tuple[dict[str, RunSpec], dict[str, Outcome], list[str]]:
    """``(todo, cached, stale)``: unique runs to execute, cached metrics by key, stale hits kept."""
    fingerprint = fingerprint or code_fingerprint()
    repeats = study.data["repeats"]
    todo: dict[str, RunSpec] = {}
    cached: dict[str, Outcome] = {}
    stale: list[str] = []
    every = study.runs + ([study.reference_run] if study.reference_run else [])
    for run in every:
        if run.key in todo or run.key in cached:
            continue
        metrics = cache.load(run.key)
        needed = 1 if run.role == "reference" else repeats
        fresh = metrics is not None and metrics.get("code") == fingerprint
        if metrics is not None and _reusable(metrics, needed, retry_failed) and (fresh or not rerun_stale):
            if not fresh:
                stale.append(run.key)
            cached[run.key] = dict(metrics, from_cache=True)
        else:
            todo[run.key] = run
    return todo, cached, stale


def _reusable(metrics: Outcome, needed: int, retry_failed: bool) -> bool:
    """Whether a cached outcome stands for its run: completed with ``needed`` timed repeats, or
    failed (unless failed runs are retried)."""
    return (metrics.get("status") == "ok" and len(metrics.get("wall_times_s", [])) >= needed) or (
        metrics.get("status") == "failed" and not retry_failed
    )


def run_study(
    study: Study,
    jobs: int = 1,
    scheduler: str | None = None,
    out_dir: str | os.PathLike[str] | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
    retry_failed: bool = False,
    rerun_stale: bool = False,
    log: Callable[[str], None] | None = None,
    on_outcome: Callable[[int, int, Outcome], None] | None = None,
    plots: bool = True,
) -> StudyReport:
    """Execute what is not cached, then write ``<name>.csv``, ``<name>.h5``, ``<name>_orders.csv``,
    ``<name>.md`` and the PNGs into ``out_dir``; return the :class:`~cosim.study.report.StudyReport`.

    ``log(text)`` receives progress lines (default: stderr); ``on_outcome(done, total, outcome)`` is
    called after each finished run is cached (tests interrupt a study from it).
    """
    log = log or (lambda text: print(text, file=sys.stderr, flush=True))
    check_reference(study)
    if cache_dir is None:
        cache_dir = default_cache_dir(study, out_dir)
    out_dir = Path(out_dir) if out_dir is not None else default_out_dir(study)
    cache = RunCache(cache_dir)
    fingerprint = code_fingerprint()
    todo, outcomes, stale = plan_runs(study, cache, retry_failed, rerun_stale, fingerprint)
    total = len(todo) + len(outcomes)
    log(f"study {study.name}: {total} distinct run(s), {len(outcomes)} cached, {len(todo)} to execute")
    if stale:
        log(f"  {len(stale)} cached run(s) were made with other solver sources; --rerun-stale reruns them")
    executed, concurrency = 0, 1
    if todo:
        executor = make_executor(jobs, scheduler)
        concurrency = executor.concurrency
        if concurrency > 1:
            log(
                f"warning: {concurrency} runs at a time on {os.cpu_count()} cores: their wall and CPU times "
                f"distort each other; the table records concurrency = {concurrency} with each run "
                "(use -j 1 for timings)"
            )
        log(f"  executing on {executor.where}")
        try:
            for run in todo.values():
                executor.submit(job_payload(run, study.data["repeats"], study.data["warmup"]))
            for payload, outcome, exc in executor.completed():
                executed += 1
                if exc is not None:
                    outcome = {
                        "key": payload["key"],
                        "title": payload["title"],
                        "status": "crashed",
                        "error": f"{type(exc).__name__}: {exc}",
                        "error_type": type(exc).__name__,
                        "has_results": False,
                    }
                else:
                    assert outcome is not None, "a job that raised nothing returned its outcome"
                    outcome.update(code=fingerprint, concurrency=concurrency)
                    outcome = cache.store(outcome)
                outcome["from_cache"] = False
                outcomes[payload["key"]] = outcome
                log(_progress_line(len(outcomes), total, outcome))
                if on_outcome is not None:
                    on_outcome(len(outcomes), total, outcome)
        except BaseException:
            executor.close(cancel=True)
            raise
        executor.close()
    out_dir.mkdir(parents=True, exist_ok=True)
    report = build_report(study, outcomes, cache)
    report.executed, report.cached = executed, total - executed
    report.stale, report.concurrency, report.out_dir = len(stale), concurrency, out_dir
    report.failed = sum(1 for o in outcomes.values() if o.get("status") != "ok")
    if plots:
        from .plots import plot_study

        report.files += plot_study(study, report, out_dir)
    report.files = [
        output.write_csv(report, out_dir / f"{study.name}.csv"),
        output.write_orders_csv(report, out_dir / f"{study.name}_orders.csv"),
        output.write_hdf5(report, out_dir / f"{study.name}.h5", study.to_yaml()),
        output.write_markdown(report, out_dir / f"{study.name}.md", study.axis_names, study.data["analysis"]["errors"]),
    ] + report.files
    return report


def _progress_line(done: int, total: int, outcome: Outcome) -> str:
    status = outcome.get("status")
    if status == "ok":
        wall = outcome.get("wall_time_s", math.nan)
        n = len(outcome.get("wall_times_s", []))
        detail = f"wall {wall:.3g} s (median of {n}), {outcome.get('fmu_calls_total', 0)} FMU calls"
    else:
        first = (outcome.get("error") or "").strip().splitlines()
        detail = f"{status}: {first[0] if first else ''}"
    return f"  [{done}/{total}] {outcome.get('title')}: {detail}"


def describe_plan(
    study: Study, out_dir: str | os.PathLike[str] | None = None, cache_dir: str | os.PathLike[str] | None = None
) -> str:
    """The runs of a study and whether each is cached (``cosim study --list``); runs nothing."""
    if cache_dir is None:
        cache_dir = default_cache_dir(study, out_dir)
    todo, cached, stale = plan_runs(study, RunCache(cache_dir))
    lines = [
        f"study {study.name}: {len(study.runs)} run(s) + {1 if study.reference_run else 0} reference; "
        f"{len(todo)} to execute, {len(cached)} cached ({len(stale)} stale); cache {cache_dir}"
    ]
    for run in study.runs + ([study.reference_run] if study.reference_run else []):
        state = "to execute" if run.key in todo else f"cached ({cached[run.key].get('status')})"
        lines.append(f"  {run.key[:12]}  {run.role:9}  {run.title}: {state}")
    return "\n".join(lines)
