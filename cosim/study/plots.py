"""PNG figures of a study: what accuracy costs (Pareto) and how errors converge (orders).

- ``<name>_pareto_<error>.png``: error against cost on log-log axes, one curve per group (the
  runs along the refine axis joined in order), the non-dominated runs ringed and the Pareto front
  drawn as a staircase.
- ``<name>_order_<error>.png``: error against the resolution h on log-log axes, one curve per
  group, the least-squares observed order in the legend and its fitted line dashed.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .report import group_label
from .schema import ERROR_COLUMNS

ERROR_LABELS = {
    "piston_max": "max |q - q_ref| over time [m]",
    "piston_l2": "RMS of q - q_ref over time [m]",
    "interface_energy": "|interface energy| at the end [J]",
    "rho_l1": "L1 error of density [kg/m3]",
    "u_l1": "L1 error of velocity [m/s]",
    "p_l1": "L1 error of pressure [Pa]",
}
COST_LABELS = {"wall_time_s": "wall time per run [s] (median of the repeats)", "cpu_time_s": "CPU time per run [s]",
               "fmu_calls_total": "FMU calls per run"}


def _pyplot():
    import matplotlib  # noqa: PLC0415 - heavy; the Agg backend must be chosen before pyplot loads
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    return plt


def plot_study(study, report, out_dir) -> list[Path]:
    cfg = study.data["analysis"]
    refine = cfg.get("refine")
    group_by = cfg.get("group_by") or [n for n in study.axis_names if n != refine]
    out_dir = Path(out_dir)
    written = []
    runs = [(run, row) for run, row in zip(study.runs, report.rows) if row["role"] == "run" and row["status"] == "ok"]
    for error in cfg["errors"]:
        column = ERROR_COLUMNS[error]
        points = [(run, row) for run, row in runs if _finite_positive(row.get(column))
                  and _finite_positive(row.get(cfg["cost"]))]
        if not points:
            report.notes.append(f"no plot of {error}: no run has a finite, positive {column}")
            continue
        written.append(_pareto(study, report, points, error, column, cfg, group_by, refine, out_dir))
        if refine and error in report.orders:
            written.append(_orders(study, report, error, group_by, refine, out_dir))
    return written


def _finite_positive(value) -> bool:
    try:
        return math.isfinite(float(value)) and float(value) > 0
    except (TypeError, ValueError):
        return False


def _groups(points, group_by, refine):
    groups = {}
    for run, row in points:
        groups.setdefault(group_label(run, group_by), []).append((run, row))
    if refine:
        for members in groups.values():
            members.sort(key=lambda item: float(item[0].values[refine]), reverse=True)
    return groups


def _pareto(study, report, points, error, column, cfg, group_by, refine, out_dir):
    plt = _pyplot()
    cost_key = cfg["cost"]
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for label, members in _groups(points, group_by, refine).items():
        x = [float(row[cost_key]) for _, row in members]
        y = [float(row[column]) for _, row in members]
        ax.loglog(x, y, "o-", ms=4, label=label or "runs")
    front = sorted((float(row[cost_key]), float(row[column])) for _, row in points if row.get(f"pareto_{error}"))
    if front:
        fx, fy = zip(*front)
        ax.loglog(fx, fy, "o", ms=11, mfc="none", mec="k", label="non-dominated (Pareto front)")
        ax.step(fx, fy, where="post", color="k", lw=0.8, alpha=0.6)
    ax.set_xlabel(COST_LABELS[cost_key])
    ax.set_ylabel(ERROR_LABELS[error])
    concurrency = {row.get("concurrency") for _, row in points}
    ax.set_title(f"{study.name}: what {error} costs\nreference: {_short(report.reference)}\n"
                 f"runs at a time: {', '.join(str(c) for c in sorted(concurrency, key=str))}", fontsize=8)
    return _save(plt, fig, ax, out_dir / f"{study.name}_pareto_{error}.png")


def _orders(study, report, error, group_by, refine, out_dir):
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for label, fit in report.orders[error].items():
        h, e = np.asarray(fit["h"]), np.asarray(fit["e"])
        keep = np.isfinite(e) & (e > 0)
        if not keep.any():
            continue
        order = fit["order"]
        text = f"{label or 'runs'}: p = {order:.2f}" if math.isfinite(order) else f"{label or 'runs'}: p = n/a"
        line, = ax.loglog(h[keep], e[keep], "o-", ms=4, label=text)
        if math.isfinite(order):
            hh = np.array([h[keep].min(), h[keep].max()])
            ax.loglog(hh, np.exp(fit["log_constant"]) * hh ** order, "--", color=line.get_color(), lw=0.8)
    resolution = study.data["analysis"]["resolution"]
    ax.set_xlabel(f"h = {refine}" if resolution == "step" else f"h = 1 / {refine}")
    ax.set_ylabel(ERROR_LABELS[error])
    ax.set_title(f"{study.name}: observed order of {error} (least-squares slope)\n"
                 f"reference: {_short(report.reference)}", fontsize=8)
    return _save(plt, fig, ax, out_dir / f"{study.name}_order_{error}.png")


def _save(plt, fig, ax, path):
    """Grid, legend and layout of both kinds of plot; the PNG written and the figure closed."""
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _short(text: str, width: int = 80) -> str:
    return text if len(text) <= width else text[:width - 3] + "..."
