"""PNG figures of a study: what accuracy costs (Pareto) and how errors converge (orders).

- ``<name>_pareto_<error>.png``: error against cost on log-log axes, one curve per group (the
  runs along the refine axis joined in order, each point labelled with its axis value), the
  non-dominated runs ringed and the Pareto front drawn as a staircase. The cost is the report's
  (:func:`cosim.study.report.cost_column`: CPU time when runs shared cores), named in the label.
- ``<name>_order_<error>.png``: error against the resolution h on log-log axes, one curve per
  group; the observed order is fitted and drawn (dashed) over the asymptotic range only
  (:func:`cosim.study.analysis.asymptotic_range`), else the legend says why there is none.
Titles say in words what is plotted; the axis labels give units.
"""

from __future__ import annotations

import math
import os
import textwrap
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, Iterable, Mapping, Sequence

import numpy as np

from . import words
from .expand import RunSpec, Study
from .report import Row, StudyReport, group_label
from .schema import ERROR_COLUMNS

if TYPE_CHECKING:  # matplotlib loads only when a study plots
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: the runs of one plot, each with its row of the table
Members = Sequence[tuple[RunSpec, Row]]

#: characters per line of a legend entry
LEGEND_WIDTH = 110

ERROR_LABELS = {
    "piston_max": "max |q - q_ref| over time [m]",
    "piston_l2": "RMS of q - q_ref over time [m]",
    "interface_energy": "|interface energy| at the end [J]",
    "rho_l1": "L1 error of density [kg/m3]",
    "u_l1": "L1 error of velocity [m/s]",
    "p_l1": "L1 error of pressure [Pa]",
}


def cost_label(column: str, concurrency: Iterable[object]) -> str:
    """The cost axis' label: what it measures, and whether the runs shared the cores."""
    shared = max((c for c in concurrency if isinstance(c, (int, float)) and c == c), default=1) > 1
    if column == "cpu_time_s":
        return "CPU time per run [s]" + (" (runs shared cores: their wall times distort each other)" if shared else "")
    if column == "wall_time_s":
        return "wall time per run [s], median of the repeats" + (
            " (runs shared cores: distorted)" if shared else " (one run at a time)"
        )
    return "FMU calls per run"


def point_labels(members: Members, refine: str | None, varying: Sequence[str]) -> list[str]:
    """Each run's label on the Pareto plot: its refine-axis value (``H = 1.2e-05 s``, ``tol =
    0.001``: named by the key the value sets), else the values of the axes that vary within its
    curve."""
    if refine:
        return [words.value_text(run.keys.get(refine, refine), run.values[refine]) for run, _ in members]
    return [", ".join(run.labels[name] for name in varying) for run, _ in members]


def _pyplot() -> ModuleType:
    import matplotlib  # noqa: PLC0415 - heavy; the Agg backend must be chosen before pyplot loads

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    return plt


def plot_study(study: Study, report: StudyReport, out_dir: str | os.PathLike[str]) -> list[Path]:
    cfg = study.data["analysis"]
    refine = cfg.get("refine")
    group_by = cfg.get("group_by") or [n for n in study.axis_names if n != refine]
    out_dir = Path(out_dir)
    written = []
    runs = [(run, row) for run, row in zip(study.runs, report.rows) if row["role"] == "run" and row["status"] == "ok"]
    for error in cfg["errors"]:
        column = ERROR_COLUMNS[error]
        points = [
            (run, row)
            for run, row in runs
            if _finite_positive(row.get(column)) and _finite_positive(row.get(report.cost))
        ]
        if not points:
            report.notes.append(f"no plot of {error}: no run has a finite, positive {column}")
            continue
        written.append(_pareto(study, report, points, error, column, cfg, group_by, refine, out_dir))
        if refine and error in report.orders:
            written.append(_orders(study, report, error, group_by, refine, out_dir))
    return written


def _finite_positive(value: Any) -> bool:
    try:
        return math.isfinite(float(value)) and float(value) > 0
    except (TypeError, ValueError):
        return False


def _groups(points: Members, group_by: Sequence[str], refine: str | None) -> dict[str, list[tuple[RunSpec, Row]]]:
    groups: dict[str, list[tuple[RunSpec, Row]]] = {}
    for run, row in points:
        groups.setdefault(group_label(run, group_by, refine), []).append((run, row))
    if refine:
        for members in groups.values():
            members.sort(key=lambda item: float(item[0].values[refine]), reverse=True)
    return groups


def _pareto(
    study: Study,
    report: StudyReport,
    points: Members,
    error: str,
    column: str,
    cfg: Mapping[str, Any],
    group_by: Sequence[str],
    refine: str | None,
    out_dir: Path,
) -> Path:
    plt = _pyplot()
    cost_key = report.cost
    varying = [name for name in study.axis_names if name not in group_by]
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for label, members in _groups(points, group_by, refine).items():
        x = [float(row[cost_key]) for _, row in members]
        y = [float(row[column]) for _, row in members]
        (line,) = ax.loglog(x, y, "o-", ms=4, label=label or "runs")
        for xi, yi, text in zip(x, y, point_labels(members, refine, varying)):
            if text:
                ax.annotate(
                    text, (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=6, color=line.get_color()
                )
    front = sorted((float(row[cost_key]), float(row[column])) for _, row in points if row.get(f"pareto_{error}"))
    if front:
        fx, fy = zip(*front)
        ax.loglog(fx, fy, "o", ms=11, mfc="none", mec="k", label="non-dominated (Pareto front)")
        ax.step(fx, fy, where="post", color="k", lw=0.8, alpha=0.6)
    ax.set_xlabel(cost_label(cost_key, [row.get("concurrency") for _, row in points]))
    ax.set_ylabel(ERROR_LABELS[error])
    ax.set_title(pareto_title(study, report, error), fontsize=8)
    return _save(plt, fig, ax, out_dir / f"{study.name}_pareto_{error}.png")


def pareto_title(study: Study, report: StudyReport, error: str) -> str:
    """What accuracy costs, in words: the error, the study, the reference."""
    what = study.data.get("description") or study.name
    return f"What {words.ERROR_WORDS[error]} costs\n{_short(what)}\nagainst {_short(report.reference)}"


def order_title(study: Study, report: StudyReport, error: str, refine: str) -> str:
    what = study.data.get("description") or study.name
    keys = dict.fromkeys(fit.get("key", refine) for fit in report.orders.get(error, {}).values()) or {refine: None}
    along = " and the ".join(words.axis_words(key)[0] for key in keys)
    return (
        f"How {words.ERROR_WORDS[error]} falls with the {along}\n{_short(what)}\n"
        f"against {_short(report.reference)}\nthe order is fitted over the asymptotic range only (dashed)"
    )


def order_legend(label: str, asymptotic: Mapping[str, Any], key: str, resolution: str) -> str:
    """A curve's legend: its order over the asymptotic range (``key``: what its values set), or why
    it has none."""
    name = label or "runs"
    if not asymptotic["h"]:
        return f"{name}: no order ({asymptotic['why_none']})"
    ends = [words.resolution_text(key, h, resolution) for h in (asymptotic["h"][0], asymptotic["h"][-1])]
    floor = f"; {asymptotic['floor']}" if asymptotic["floor"] else ""
    return f"{name}: p = {asymptotic['order']:.2f} from {ends[0]} to {ends[1]}{floor}"


def _orders(study: Study, report: StudyReport, error: str, group_by: Sequence[str], refine: str, out_dir: Path) -> Path:
    plt = _pyplot()
    resolution = study.data["analysis"]["resolution"]
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for label, fit in report.orders[error].items():
        h, e = np.asarray(fit["h"]), np.asarray(fit["e"])
        keep = np.isfinite(e) & (e > 0)
        if not keep.any():
            continue
        asymptotic = fit["asymptotic"]
        legend = order_legend(label, asymptotic, fit.get("key", refine), resolution)
        (line,) = ax.loglog(h[keep], e[keep], "o-", ms=4, label=legend)
        if asymptotic["h"]:
            hh = np.array([min(asymptotic["h"]), max(asymptotic["h"])])
            ax.loglog(
                hh, np.exp(asymptotic["log_constant"]) * hh ** asymptotic["order"], "--", color=line.get_color(), lw=1.2
            )
    keys = list(dict.fromkeys(fit.get("key", refine) for fit in report.orders[error].values()))
    ax.set_xlabel("; ".join(_resolution_label(key, resolution) for key in keys))
    ax.set_ylabel(ERROR_LABELS[error])
    ax.set_title(order_title(study, report, error, refine), fontsize=8)
    return _save(plt, fig, ax, out_dir / f"{study.name}_order_{error}.png")


def _resolution_label(key: str, resolution: str) -> str:
    axis, symbol, unit = words.axis_words(key)
    if resolution != "step":
        return f"1 / {symbol} ({axis})"
    return f"{axis} {symbol} [{unit}]" if unit else f"{axis} {symbol}"


def _save(plt: ModuleType, fig: Figure, ax: Axes, path: Path) -> Path:
    """Grid, legend and layout of both kinds of plot; the PNG written and the figure closed. The
    legend goes below the axes, each entry wrapped, so that no reason for a missing order hides
    the data."""
    ax.grid(True, which="both", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(
        handles,
        [textwrap.fill(label, LEGEND_WIDTH) for label in labels],
        fontsize=7,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.12),
        ncol=1,
        frameon=False,
    )
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _short(text: str, width: int = 100) -> str:
    return text if len(text) <= width else text[: width - 3] + "..."
