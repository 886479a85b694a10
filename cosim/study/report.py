"""From finished runs to the study's table: references, errors, observed orders, Pareto flags.

Everything here reads the cached results files; nothing runs a simulation, so changing the
analysis (errors to plot, grouping) costs seconds, not a rerun.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from fluid.arrays import FloatArray

from ..results import read_results
from ..scenario import Scenario, Timing
from . import analysis, metrics, words
from .cache import RunCache
from .expand import RunSpec, Study
from .reference import Reference, ResultsData, TabulatedReference, exact_reference_for, richardson
from .schema import ERROR_COLUMNS

#: one row of the table: column -> value (a number, a flag or text)
Row = dict[str, Any]
#: a run's outcome: its measurements as cached (:func:`cosim.study.worker.execute_job`), or a crash record
Outcome = dict[str, Any]
#: an observed order as plain data: order, log_constant, points, local, h, e, key, asymptotic
Fit = dict[str, Any]
#: run key -> the errors of the run (column -> value)
RunErrors = dict[str, dict[str, float]]

#: columns in the order the table shows them; axis columns go after "run"
LEADING = ("run", "role")
TRAILING = (
    "status",
    "error",
    "warning",
    "cached",
    "concurrency",
    "load_average_1min",
    "repeats",
    "wall_time_s",
    "wall_time_min_s",
    "cpu_time_s",
    "fmu_calls_total",
    "fluid_do_steps",
    "structure_do_steps",
    "steps",
    "steps_rejected",
    "iterations_mean",
    "iterations_max",
    "interface_energy_J",
    "interface_energy_error_J",
    "interface_energy_rel",
    "interface_energy_max_J",
    "piston_max_m",
    "piston_l2_m",
    "piston_max_rel",
    "tolerance_ratio",
    "energy_tolerance_ratio",
    "rho_l1",
    "u_l1",
    "p_l1",
)


@dataclass
class StudyReport:
    """The outcome of a study: one row per run, the fits, and what was executed."""

    name: str
    rows: list[Row]
    columns: list[str]
    reference: str
    orders: dict[str, dict[str, Fit]] = field(default_factory=dict)  #: error -> group label -> its fit
    richardson_orders: dict[str, dict[str, float]] = field(default_factory=dict)  #: group label -> {quantity: p}
    notes: list[str] = field(default_factory=list)
    executed: int = 0
    cached: int = 0
    stale: int = 0
    failed: int = 0
    concurrency: int = 1
    cost: str = "wall_time_s"  #: the column the Pareto fronts use (:func:`cost_column`)
    out_dir: Path | None = None
    files: list[Path] = field(default_factory=list)

    def text(self) -> str:
        lines = [
            f"study {self.name}: {len(self.rows)} rows; {self.executed} run(s) executed, {self.cached} from "
            f"the cache, {self.failed} failed",
            f"  reference: {self.reference}",
        ]
        for error, groups in self.orders.items():
            for group, fit in groups.items():
                local = ", ".join(f"{p:.2f}" for p in fit["local"])
                asymptotic = fit["asymptotic"]
                over = (
                    f"{asymptotic['order']:.2f} over the {len(asymptotic['h'])} finest points, the asymptotic range"
                    if asymptotic["h"]
                    else f"none in an asymptotic range ({asymptotic['why_none']})"
                )
                lines.append(
                    f"  observed order of {error}: {group or 'all runs'}: {over}; {fit['order']:.2f} "
                    f"by least squares over all {fit['points']} points; successive, coarsest first: "
                    f"{local or '-'}"
                )
        for group, orders in self.richardson_orders.items():
            text = ", ".join(f"{k} {v:.2f}" for k, v in orders.items())
            lines.append(f"  Richardson orders used ({group or 'all runs'}): {text}")
        lines += [f"  note: {n}" for n in self.notes]
        lines += [f"  {path}" for path in self.files]
        return "\n".join(lines)


def h_of(value: Any, resolution: str) -> float:
    """The resolution h of a refine-axis value: the value itself (a step) or its inverse (a count)."""
    value = float(value)
    return value if resolution == "step" else 1.0 / value


def group_label(run: RunSpec, group_by: Sequence[str], refine: str | None = None) -> str:
    """The curve a run belongs to: the labels of the ``group_by`` axes, after the run's family when
    ``refine`` is a series axis (each family its own curve)."""
    family = [run.series[refine]] if refine is not None and refine in run.series else []
    return ", ".join(family + [run.labels[name] for name in group_by])


def energy_tolerance_ratio(scenario: Scenario, energy_max: float, work_exchanged: float) -> float:
    """An adaptive run's largest interface energy over the energy tolerance it was given at the end,
    ``energy_tolerance * W + energy_absolute`` (NaN: a fixed step, or no energy tolerance)."""
    control = scenario.coupling.step_control
    if control is None or control.get("energy_tolerance") is None:
        return math.nan
    return energy_max / (control["energy_tolerance"] * work_exchanged + control["energy_absolute"])


def tolerance_ratio(scenario: Scenario, piston_max_m: float, piston_max_rel: float) -> float:
    """An adaptive run's largest displacement error over the displacement tolerance it was given,
    ``tolerance * max |q_ref| + absolute`` (NaN: a fixed step, or no displacement tolerance)."""
    control = scenario.coupling.step_control
    if control is None or control.get("tolerance") is None or not piston_max_rel > 0:
        return math.nan
    scale = piston_max_m / piston_max_rel
    return piston_max_m / (control["tolerance"] * scale + control["absolute"])


def build_report(study: Study, outcomes: dict[str, Outcome], cache: RunCache) -> StudyReport:
    """``outcomes``: run key -> metrics dict (as cached, or a crash record with ``status``)."""
    data = study.data
    analysis_cfg = data["analysis"]
    refine = analysis_cfg.get("refine")
    group_by = analysis_cfg.get("group_by") or [n for n in study.axis_names if n != refine]
    loaded: dict[str, ResultsData | None] = {}

    def results(run: RunSpec) -> ResultsData | None:
        if run.key not in loaded:
            m = outcomes.get(run.key, {})
            loaded[run.key] = read_results(cache.results_path(run.key)) if m.get("has_results") else None
        return loaded[run.key]

    compared = study.runs + ([study.reference_run] if study.reference_run else [])
    t_grid = _time_grid([r.scenario.timing for r in compared])
    errors, reference_text, rich_orders, notes = _errors(study, outcomes, results, t_grid, group_by)

    rows = []
    for run in compared:
        m = outcomes.get(run.key, {})
        row: Row = {"run": run.title, "role": run.role}
        row.update({name: run.labels.get(name, "") for name in study.axis_names})
        if refine:
            row["h"] = h_of(run.values[refine], analysis_cfg["resolution"]) if refine in run.values else math.nan
        walls = m.get("wall_times_s") or []
        row.update(
            status=m.get("status", "missing"),
            error=_one_line(m.get("error", "")),
            warning=_one_line(" | ".join(m.get("warnings", []))),
            cached=bool(m.get("from_cache", False)),
            concurrency=m.get("concurrency", math.nan),
            load_average_1min=m.get("load_average_1min", math.nan),
            repeats=len(walls),
            wall_time_s=m.get("wall_time_s", math.nan),
            wall_time_min_s=min(walls) if walls else math.nan,
            cpu_time_s=m.get("cpu_time_s", math.nan),
            fmu_calls_total=m.get("fmu_calls_total", math.nan),
            fluid_do_steps=m.get("fluid_do_steps", math.nan),
            structure_do_steps=m.get("structure_do_steps", math.nan),
            steps=m.get("steps_done", math.nan),
            iterations_mean=m.get("iterations_mean", math.nan),
            iterations_max=m.get("iterations_max", math.nan),
            interface_energy_J=m.get("interface_energy_J", math.nan),
        )
        if m.get("status") == "ok":
            row.update(errors.get(run.key, {}))
            run_data = results(run)
            if run_data is not None and "step_control/rejected" in run_data:  # an adaptive run's redone steps
                row["steps_rejected"] = float(np.sum(run_data["step_control/rejected"]))
            if "piston_max_m" in row:
                row["tolerance_ratio"] = tolerance_ratio(run.scenario, row["piston_max_m"], row["piston_max_rel"])
            if "interface_energy_max_J" in row:
                row["energy_tolerance_ratio"] = energy_tolerance_ratio(
                    run.scenario, row["interface_energy_max_J"], m.get("work_exchanged_J", math.nan)
                )
        row["key"] = run.key
        rows.append(row)

    return analyse_rows(study, compared, rows, reference_text, rich_orders, notes)


def analyse_rows(
    study: Study,
    compared: Sequence[RunSpec],
    rows: list[Row],
    reference_text: str,
    rich_orders: dict[str, dict[str, float]] | None = None,
    notes: list[str] | None = None,
) -> StudyReport:
    """The report of a study's table: ``rows`` (one per run of ``compared``, errors filled) with their
    Pareto flags, the cost column they use and the observed orders. :func:`build_report` calls it
    after reading the results; a table already written can be analysed again without them."""
    analysis_cfg = study.data["analysis"]
    refine = analysis_cfg.get("refine")
    group_by = analysis_cfg.get("group_by") or [n for n in study.axis_names if n != refine]
    run_rows = [(run, row) for run, row in zip(compared, rows) if run.role == "run"]
    report = StudyReport(
        study.name,
        rows,
        _columns(rows, study, refine),
        reference_text,
        richardson_orders=rich_orders or {},
        notes=notes or [],
        cost=cost_column(analysis_cfg["cost"], [row for _, row in run_rows]),
    )
    floor = _floor_cause(study.data["reference"])
    for error in analysis_cfg["errors"]:
        column = ERROR_COLUMNS[error]
        ok = [(run, row) for run, row in run_rows if row["status"] == "ok"]
        cost = np.array([_num(row.get(report.cost)) for _, row in ok])
        err = np.array([_num(row.get(column)) for _, row in ok])
        front = analysis.pareto_front(cost, err) if ok else np.zeros(0, bool)
        flags = {id(row): bool(f) for (_, row), f in zip(ok, front)}
        for _, row in run_rows:
            row[f"pareto_{error}"] = flags.get(id(row), False)
        if refine:
            cause = "at another error's floor finer than {at}" if error == "interface_energy" else floor
            report.orders[error] = _orders(ok, column, group_by, refine, analysis_cfg["resolution"], cause)
    report.columns = _columns(rows, study, refine)
    return report


def reference_text(study: Study) -> str:
    """What the study's errors are measured against, in words."""
    ref_cfg = study.data["reference"]
    if ref_cfg.get("exact"):
        return exact_reference_for(study.runs[0].scenario, "the first run").description
    if "run" in ref_cfg:
        overrides = ", ".join(f"{k}={v}" for k, v in ref_cfg["run"]["set"].items())
        return f"the run {ref_cfg['run']['name']!r} ({overrides})"
    if "richardson" in ref_cfg:
        order = ref_cfg["richardson"]["order"]
        return (
            f"Richardson extrapolation along {ref_cfg['richardson']['axis']} from the two finest runs of each "
            "group, order " + (f"{order:g} (assumed)" if order is not None else "estimated from the three finest")
        )
    return "none (only the interface energy, whose exact value is 0)"


def _errors(
    study: Study,
    outcomes: dict[str, Outcome],
    results: Callable[[RunSpec], ResultsData | None],
    t_grid: FloatArray,
    group_by: Sequence[str],
) -> tuple[RunErrors, str, dict[str, dict[str, float]], list[str]]:
    ref_cfg = study.data["reference"]
    errors: RunErrors = {}
    rich_orders: dict[str, dict[str, float]] = {}
    notes: list[str] = []
    ok: list[tuple[RunSpec, ResultsData]] = []  # the runs that completed, with their results
    for run in study.runs:
        data = results(run) if outcomes.get(run.key, {}).get("status") == "ok" else None
        if data is not None:
            ok.append((run, data))
    if ref_cfg.get("exact"):
        text = None
        for run, data in ok:
            exact = exact_reference_for(run.scenario, f"the run {run.title}")
            text = text or exact.description
            errors[run.key] = metrics.run_errors(data, exact, t_grid)
        return errors, text or "exact Riemann solution", rich_orders, notes
    reference: Reference | None
    if "run" in ref_cfg:
        ref_run = study.reference_run
        assert ref_run is not None, "load_study resolves the reference run of a `run` reference"
        name = ref_cfg["run"]["name"]
        text = reference_text(study)
        ref_data = results(ref_run) if outcomes.get(ref_run.key, {}).get("status") == "ok" else None
        reference = TabulatedReference.from_results(ref_data, text) if ref_data is not None else None
        if reference is None:
            notes.append(f"the reference run {name!r} did not complete: only interface energy errors are reported")
        for run, data in ok:
            errors[run.key] = metrics.run_errors(data, reference, t_grid)
        return errors, text, rich_orders, notes
    if "richardson" in ref_cfg:
        axis = ref_cfg["richardson"]["axis"]
        order = ref_cfg["richardson"]["order"]
        others = [n for n in study.axis_names if n != axis]
        text = reference_text(study)
        groups: dict[str, list[tuple[RunSpec, ResultsData]]] = {}
        left_out: dict[str, list[str]] = {}
        for run, data in ok:
            groups.setdefault(group_label(run, others), []).append((run, data))
        for label, members in groups.items():
            members.sort(key=lambda member: float(member[0].values[axis]))
            try:
                reference, used, skipped = richardson(
                    [(float(run.values[axis]), data) for run, data in members], t_grid, order, f"Richardson ({label})"
                )
            except ValueError as exc:
                notes.append(f"no Richardson reference for {label or 'the runs'}: {exc}")
                reference = None
            else:
                rich_orders[label] = used
                for reason in skipped:  # one note per reason, naming every group it applies to
                    left_out.setdefault(reason, []).append(label or "the runs")
            for run, data in members:
                errors[run.key] = metrics.run_errors(data, reference, t_grid)
        notes += [f"Richardson leaves out {reason} ({', '.join(labels)})" for reason, labels in left_out.items()]
        return errors, text, rich_orders, notes
    for run, data in ok:
        errors[run.key] = metrics.run_errors(data, None, t_grid)
    return errors, reference_text(study), rich_orders, notes


def cost_column(configured: str, rows: Sequence[Row]) -> str:
    """The cost column of the fronts: ``configured``, or for ``time`` the CPU time when any run
    shared the cores with another (``concurrency`` > 1: their wall times distort each other), else
    the wall time."""
    if configured != "time":
        return configured
    shared = any(_num(row.get("concurrency")) > 1 for row in rows)
    return "cpu_time_s" if shared else "wall_time_s"


def _floor_cause(ref_cfg: Mapping[str, Any]) -> str:
    """What an error that stops falling with h has reached, given the study's reference ({at}: the
    resolution it stops at)."""
    if "run" in ref_cfg or "richardson" in ref_cfg:
        return "at the reference's floor finer than {at}"
    return (
        "at another error's floor finer than {at} (the reference is exact)"
        if ref_cfg.get("exact")
        else "at another error's floor finer than {at}"
    )


def _asymptotic(h: list[float], e: list[float], floor_cause: str, at: Callable[[float], str]) -> dict[str, Any]:
    """:func:`analysis.asymptotic_range` as plain data, its reason for no order in words; ``at(h)``
    names a resolution by its axis value."""
    found = analysis.asymptotic_range(h, e)
    floor = floor_cause.format(at=at(found.floor_below)) if found.floor_below is not None else ""
    why = found.why_none
    if why and floor:
        why = floor if why.startswith("the error does not fall") else f"{floor}; above it {why}"
    fit = found.fit
    return {
        "h": list(found.h),
        "e": list(found.e),
        "order": fit.order if fit else math.nan,
        "log_constant": fit.log_constant if fit else math.nan,
        "floor": floor,
        "why_none": why,
    }


def _orders(
    ok: Sequence[tuple[RunSpec, Row]],
    column: str,
    group_by: Sequence[str],
    refine: str,
    resolution: str,
    floor_cause: str,
) -> dict[str, Fit]:
    groups: dict[str, list[tuple[float, float]]] = {}
    keys: dict[str, str] = {}
    for run, row in ok:
        label = group_label(run, group_by, refine)
        keys[label] = run.keys.get(refine, refine)
        groups.setdefault(label, []).append((h_of(run.values[refine], resolution), _num(row.get(column))))
    out: dict[str, Fit] = {}
    for label, points in groups.items():
        points.sort()
        h = [p[0] for p in points]
        e = [p[1] for p in points]
        fit = analysis.observed_order(h, e)
        key = keys[label]
        out[label] = {
            "key": key,
            "order": fit.order,
            "log_constant": fit.log_constant,
            "points": fit.points,
            "local": analysis.local_orders(h, e),
            "h": h,
            "e": e,
            "asymptotic": _asymptotic(h, e, floor_cause, partial(words.resolution_text, key, resolution=resolution)),
        }
    return out


def _time_grid(timings: Sequence[Timing]) -> FloatArray:
    t_start = max(t.t0 for t in timings)
    t_end = min(t.t1 for t in timings)
    step = max(t.H for t in timings)
    return metrics.common_time_grid(t_start, t_end, step)


def _columns(rows: Sequence[Row], study: Study, refine: str | None) -> list[str]:
    columns = list(LEADING) + study.axis_names + (["h"] if refine else []) + list(TRAILING)
    extra = sorted({k for row in rows for k in row if k not in columns and k != "key"})
    snapshot_cols = [k for k in extra if "@" in k]
    rest = [k for k in extra if "@" not in k]
    return columns + snapshot_cols + rest + ["key"]


def _num(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _one_line(text: object) -> str:
    return " | ".join(line.strip() for line in str(text).splitlines() if line.strip())
